# A small parameter study: thesis case 2 (two balls, head-on, normal dashpot) for five normal
# damping ratios, each run checked against the damped-oscillator e_n and t_c of its config.
# Takes about a minute on two cores (most of it compiling the kernel once):
#   granflow sweep configs/sweeps/case2_beta_n.yaml            # runs in ./case2_beta_n_runs/
#   granflow sweep configs/sweeps/case2_beta_n.yaml --dry-run  # list and validate the runs
base: ../thesis/case2_head_on_tension.yaml
parameters:
  damping.0.beta_n: [0.0, 0.1, 0.2, 0.3, 0.5]
outputs: [collisions.0.e_n, collisions.0.t_c, final.kinetic_energy, run.steps]
plot: {timeseries: energy, column: kinetic, x: t}
threads_per_worker: 1
retries: 2
