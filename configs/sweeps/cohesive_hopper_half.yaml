# The half-hopper symmetry variant (thesis section 6.3): x >= 0 only, a frictionless symmetry
# wall on the axis (configs/hopper/cohesive/small/fill_half.yaml, discharge_half.yaml). Three
# half fills (seeds 1-3), Bo = 0 and 20 without vibration, 0.6 s each, as the same points of
# cohesive_hopper_replicas.yaml: the half's particles discharged against half the full's.
#   granflow sweep configs/sweeps/cohesive_hopper_half.yaml
#   python docs/scripts/make_cohesive_hopper_figures.py --replicas
base: ../hopper/cohesive/small/discharge_half.yaml
fill:
  base: ../hopper/cohesive/small/fill_half.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_half_fills
seeds: [1, 2, 3]
parameters:
  contact_model.f0: [0.0, 2.086]            # Bo = 0, 20 (m g = 0.1043 N)
fixed:
  integration.duration: 0.6
  diagnostics:
    - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
    - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 10.0, window: 0.1,
       abutments: [[symmetry, right], [insert, right]], rest_speed: 0.25, pictures: true}
outputs: [arching.arched, arching.t_first_arch, arching.t_break, arching.time_to_break,
          arching.blocked_at_end, arching.blocked_fraction, arching.discharged,
          arching.mass_discharged, arching.span, flow.mean_rate, run.steps]
directory: runs/sweeps/cohesive_hopper_half
