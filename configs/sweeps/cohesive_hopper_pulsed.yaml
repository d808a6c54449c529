# Pulsed insert vibration (thesis 6.3): bursts of t_on = 0.1 s, idle t_off = 0.05 / 0.1 / 0.2 s,
# at 50 and 200 Hz, v_peak 0.05 and 0.2 m/s, Bo = 10, 20, 50, three fills each:
# 3 x 3 x 2 x 2 x 3 = 108 discharges; compare with the same (f, v_peak) points of
# cohesive_hopper_continuous.yaml.
#   granflow sweep configs/sweeps/cohesive_hopper_pulsed.yaml
base: ../hopper/cohesive/small/discharge_insert_pulsed.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_fills
seeds: [1, 2, 3]
parameters:
  contact_model.f0: [1.043, 2.086, 5.215]   # Bo = 10, 20, 50
  wall_drivers.0.t_off: [0.05, 0.1, 0.2]
  wall_drivers.0.frequency: [50.0, 200.0]
  wall_drivers.0.v_peak: [0.05, 0.2]
fixed:
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.5}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
       abutments: [[left, baffle], [baffle, right], [left, right]], rest_speed: 0.25}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.time_to_break,
          arching.blocked_at_end, arching.blocked_fraction, arching.discharged,
          arching.mass_discharged, flow.mean_rate, run.steps]
directory: runs/sweeps/cohesive_hopper_pulsed
