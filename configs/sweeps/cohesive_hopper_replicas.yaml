# The smallest cohesive-hopper sweep with replicas (docs/studies/cohesive-hopper.md): three
# fills (seeds 1-3), then from each Bo = 0, 10, 20 x no vibration / the insert vibrated at
# 50 Hz with v_peak 0.2 m/s (Gamma = 6.4), 0.6 s of discharge each: 3 fills + 18 discharges,
# so every point has three replicas and an error bar (about 30 CPU-minutes on one core).
#   granflow sweep configs/sweeps/cohesive_hopper_replicas.yaml
#   python docs/scripts/make_cohesive_hopper_figures.py --replicas
# The fills are shared with the reference, continuous and pulsed sweeps (fill.directory).
base: ../hopper/cohesive/small/discharge_insert_50hz.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_fills
seeds: [1, 2, 3]
parameters:
  contact_model.f0: [0.0, 1.043, 2.086]     # Bo = 0, 10, 20 (m g = 0.1043 N)
  wall_drivers.0.v_peak: [0.0, 0.2]         # none; 50 Hz at 0.2 m/s (Gamma = 6.4)
fixed:
  integration.duration: 0.6
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
       abutments: [[left, baffle], [baffle, right], [left, right]], rest_speed: 0.25,
       pictures: true}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.time_to_break,
          arching.blocked_at_end, arching.blocked_fraction, arching.discharged,
          arching.mass_discharged, arching.span, flow.mean_rate, run.steps]
directory: runs/sweeps/cohesive_hopper_replicas
