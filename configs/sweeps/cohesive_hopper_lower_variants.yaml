# What else breaks the arch (docs/studies/cohesive-hopper.md): the fills of
# cohesive_hopper_lower.yaml (the small cohesive hopper filled below its insert, seeds 1 and 2,
# the same fill directory, so they run once), then one discharge per vibration below, switched on
# at t = 0.15 s once the outlet has arched, 0.4 s each: lower and higher frequency at the same
# Gamma (larger and smaller amplitude), the vessel walls instead of the insert, both together,
# and a stronger cohesion (Bo = 50). mode zip: the k-th values of every list make one run.
#   granflow sweep configs/sweeps/cohesive_hopper_lower_variants.yaml    # 2 fills + 22 runs
#   python docs/scripts/make_cohesive_hopper_figures.py --variants
base: ../hopper/cohesive/small/discharge_insert_50hz.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed:
    integration.duration: 0.3
    generate.region: [[-0.15, 0.0], [0.15, 0.0], [0.15, 0.1], [0.325, 0.45], [-0.325, 0.45],
                      [-0.15, 0.1]]
    diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                   every: 1.0e-3}]
  directory: runs/sweeps/cohesive_hopper_lower_fills
seeds: [1, 2]
mode: zip
parameters:       # Gamma = 2 pi f v_peak / g; amplitude v_peak / (2 pi f)
  contact_model.f0: [2.086, 2.086, 2.086, 2.086, 2.086,     # Bo = 20
                     5.215, 5.215, 5.215, 5.215, 5.215, 5.215]   # Bo = 50
  wall_drivers.0.walls: [[insert], [vessel], [insert], [insert], [insert],
                         [insert], [insert], [insert], [vessel], [insert, vessel], [insert]]
  wall_drivers.0.frequency: [50.0, 50.0, 10.0, 10.0, 200.0, 50.0, 50.0, 50.0, 50.0, 50.0, 10.0]
  wall_drivers.0.v_peak: [0.05, 0.2, 1.0, 0.2, 0.05, 0.0, 0.2, 0.4, 0.2, 0.2, 1.0]
fixed:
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
directory: runs/sweeps/cohesive_hopper_lower_variants
workers: 1
