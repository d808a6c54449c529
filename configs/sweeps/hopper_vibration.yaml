# Vibration frequency x peak velocity of the insert on the small hopper (thesis 6.3: "a wider
# range of vibration frequencies and amplitudes"): 3 x 3 = 9 discharges of 1 s, all from the
# same loaded state. Run from the repository root, after the small fill:
#   granflow run configs/hopper/small/fill.yaml
#   granflow sweep configs/sweeps/hopper_vibration.yaml
base: ../hopper/small/discharge_50hz.yaml
parameters:
  wall_drivers.0.frequency: [15.0, 50.0, 150.0]
  wall_drivers.0.v_peak: [0.005, 0.05, 0.2]
fixed:
  integration.duration: 1.0
  diagnostics: [{kind: flow, line_y: 0.0, every: 1.0e-3}]
outputs: [flow.total, flow.mean_rate, flow.t_50, run.steps]
plot: {timeseries: flow, column: cumulative, x: t}
directory: runs/sweeps/hopper_vibration
threads_per_worker: 1
retries: 2
