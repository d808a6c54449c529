# The cohesive small hopper with the insert (cone and baffle) vibrated horizontally, continuous
# sinusoid: Bond number x frequency x v_peak (Gamma = 2 pi f v_peak / g from 0.06 to 51),
# three fills (seeds 1-3) each: 5 x 4 x 3 x 3 = 180 discharges of up to 1 s.
#   granflow sweep configs/sweeps/cohesive_hopper_continuous.yaml
# Vibrating the walls instead: --set is not for sweeps; copy this file with
# base: ../hopper/cohesive/small/discharge_walls_50hz.yaml.
base: ../hopper/cohesive/small/discharge_insert_50hz.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_fills
seeds: [1, 2, 3]
parameters:
  contact_model.f0: [0.0, 0.5215, 1.043, 2.086, 5.215]   # Bo = 0, 5, 10, 20, 50
  wall_drivers.0.frequency: [10.0, 50.0, 200.0, 400.0]
  wall_drivers.0.v_peak: [0.01, 0.05, 0.2]
fixed:
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
       abutments: [[left, baffle], [baffle, right], [left, right]], rest_speed: 0.25}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.time_to_break,
          arching.blocked_at_end, arching.blocked_fraction, arching.discharged,
          arching.mass_discharged, flow.mean_rate, run.steps]
directory: runs/sweeps/cohesive_hopper_continuous
