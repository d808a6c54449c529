# The flow/no-flow map of the cohesive small hopper over (Bond number, vibration intensity)
# (docs/studies/cohesive-hopper.md): two fills (seeds 1 and 2, shared with the replica,
# reference, continuous and pulsed sweeps), then from each Bo = 20, 50 x the insert vibrated
# horizontally at 50 Hz with v_peak = 0 (none), 0.05, 0.2 and 0.4 m/s (Gamma = 2 pi f v_peak / g
# = 0, 1.6, 6.4, 12.8), 0.6 s of discharge each (a blocked run stops 0.3 s after its last
# crossing): 2 fills + 16 discharges, two replicas per point (sized for a shared 2-core
# machine; add seed 3 and v_peak 0.1 for the fuller map). Bo = 10 at Gamma = 0 and 6.4:
# cohesive_hopper_replicas.yaml.
#   granflow sweep configs/sweeps/cohesive_hopper_gamma.yaml
#   python docs/scripts/make_cohesive_hopper_figures.py --gamma
base: ../hopper/cohesive/small/discharge_insert_50hz.yaml
fill:
  base: ../hopper/cohesive/small/fill.yaml
  fixed: {diagnostics: [{kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05,
                         every: 1.0e-3}]}
  directory: runs/sweeps/cohesive_hopper_fills
seeds: [1, 2]
parameters:
  contact_model.f0: [2.086, 5.215]                       # Bo = 20, 50 (m g = 0.1043 N)
  wall_drivers.0.v_peak: [0.0, 0.05, 0.2, 0.4]            # Gamma = 32.0 s/m x v_peak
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
directory: runs/sweeps/cohesive_hopper_gamma
workers: 1
