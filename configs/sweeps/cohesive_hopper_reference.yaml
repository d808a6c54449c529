# The cohesive small hopper without vibration (docs/studies/cohesive-hopper.md): Bond number
# Bo = f0 / (m g) = 0, 5, 10, 20, 50 (m g = 0.1043 N), three fills (seeds 1-3), one discharge of
# up to 1 s from each (stopped 0.3 s after the last particle crossed the outlet).
#   granflow sweep configs/sweeps/cohesive_hopper_reference.yaml      # 15 runs + 3 fills
# The fills are shared with cohesive_hopper_continuous.yaml and _pulsed.yaml (fill.directory).
base: ../hopper/cohesive/small/discharge.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_fills
seeds: [1, 2, 3]
parameters:
  contact_model.f0: [0.0, 0.5215, 1.043, 2.086, 5.215]   # Bo = 0, 5, 10, 20, 50
fixed:
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
       abutments: [[left, baffle], [baffle, right], [left, right]], pictures: true}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.blocked_at_end,
          arching.discharged, arching.mass_discharged, arching.span, flow.mean_rate, run.steps]
plot: {timeseries: flow, column: cumulative, x: t}
directory: runs/sweeps/cohesive_hopper_reference
