# The coarse cohesive-hopper study that docs/studies/cohesive-hopper.md shows (run on a busy
# 2-core machine): one fill (seed 1), then Bo = 0 and 20 x insert vibration at 50 Hz with
# v_peak = 0 (none), 0.05 and 0.2 m/s (Gamma = 0, 1.6, 6.4), 0.6 s of discharge each.
#   granflow sweep configs/sweeps/cohesive_hopper_coarse.yaml
#   python docs/scripts/make_cohesive_hopper_figures.py
# The full study: cohesive_hopper_reference.yaml, _continuous.yaml, _pulsed.yaml (same fill).
base: ../hopper/cohesive/small/discharge_insert_50hz.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_fills
seeds: [1]
parameters:
  contact_model.f0: [0.0, 2.086]            # Bo = 0, 20
  wall_drivers.0.v_peak: [0.0, 0.05, 0.2]
fixed:
  integration.duration: 0.6
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
       abutments: [[left, baffle], [baffle, right], [left, right]], rest_speed: 0.25,
       pictures: true}
    - {kind: pictures, every: 0.1, colour_by: layer, layers: 10}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.time_to_break,
          arching.blocked_at_end, arching.blocked_fraction, arching.discharged,
          arching.mass_discharged, arching.span, flow.mean_rate, run.steps]
plot: {timeseries: flow, column: cumulative, x: t}
directory: runs/sweeps/cohesive_hopper_coarse
