# The arch that vibration breaks, cheaply (docs/studies/cohesive-hopper.md; the fast test
# tests/hopper/test_cohesive_arch_break.py is its seed 3 at v_peak 0 and 0.2): the small cohesive
# hopper filled only below its insert (the vessel cut at 0.45 m above the outlet: about 210
# disks instead of 1,004, 0.3 s of settling), five fills (seeds 1-5), then from each a discharge
# at Bo = 20 with the insert vibrated horizontally at 50 Hz from t = 0.15 s (after the first
# window has judged the outlet) with v_peak = 0 (none), 0.1 and 0.2 m/s (Gamma = 0, 3.2, 6.4),
# 0.4 s each: 5 fills + 15 discharges, a few CPU-minutes.
#   granflow sweep configs/sweeps/cohesive_hopper_lower.yaml
#   python docs/scripts/make_cohesive_hopper_figures.py --lower
base: ../hopper/cohesive/small/discharge_insert_50hz.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed:
    integration.duration: 0.3
    # the small hopper's vessel (A-B, B-F widened at the hopper's slope, E-F) up to 0.45 m
    generate.region: [[-0.15, 0.0], [0.15, 0.0], [0.15, 0.1], [0.325, 0.45], [-0.325, 0.45],
                      [-0.15, 0.1]]
    diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                   every: 1.0e-3}]
  directory: runs/sweeps/cohesive_hopper_lower_fills
seeds: [1, 2, 3, 4, 5]
parameters:
  wall_drivers.0.v_peak: [0.0, 0.1, 0.2]    # none; Gamma = 3.2, 6.4
fixed:
  contact_model.f0: 2.086                   # Bo = 20 (m g = 0.1043 N)
  wall_drivers.0.start: 0.15
  integration.duration: 0.4
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.4}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
       abutments: [[left, baffle], [baffle, right], [left, right]], rest_speed: 0.25,
       pictures: true}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.time_to_break,
          arching.blocked_at_end, arching.blocked_fraction, arching.discharged,
          arching.mass_discharged, arching.span, flow.mean_rate, run.steps]
directory: runs/sweeps/cohesive_hopper_lower
workers: 1
