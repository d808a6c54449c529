# The simulated yield locus YL1 (thesis Table A2) in the larger cell (12 d x 12 d x 10 d, about
# 1,300 spheres, sawtooth base and lid; docs/studies/shear-cell.md): two packings, each
# consolidated and pre-sheared once (the fill stage), then sheared at the thesis' four normal
# stresses from its pre-shear's checkpoint. Run from the repository root, then write the trial
# table that granflow shear reads (the pre-shear values come from the fills):
#   granflow sweep configs/sweeps/shear_cell_yl1_large.yaml
#   python -m granflow.studies.shear_cell table runs/sweeps/shear_cell_yl1_large/summary.csv \
#       runs/shear_cell_large/sim_yield_locus_0mms_YL1.csv --v-peak 0
#   granflow shear runs/shear_cell_large/
base: ../shear_cell/shear_yl1_large.yaml
fill:
  base: ../shear_cell/preshear_yl1_large.yaml
  link: start_from.checkpoint
mode: zip
parameters:
  wall_drivers.0.stages.2.stress: [2232.0, 1810.0, 1390.0, 1111.0]
  wall_drivers.0.stages.3.stress: [2232.0, 1810.0, 1390.0, 1111.0]
seeds: [1, 2]
seed_key: pack.seed
outputs: [shear_cell.sigma, shear_cell.tau_peak, shear_cell.tau_end, run.steps]
plot: {timeseries: shear_cell, column: tau, x: t}
directory: runs/sweeps/shear_cell_yl1_large
cache_dir: runs/sweeps/.cache_shear_cell   # one compile for all the shear-cell sweeps
workers: 1
threads_per_worker: 1
retries: 1
