# The simulated yield locus YL2 (thesis Table A3: pre-shear at 4051 Pa, shear at the
# thesis' four normal stresses), two trials per point (two packings), as in the thesis; one
# granflow run each: consolidation, pre-shear, unloading, shear (docs/studies/shear-cell.md).
# Run from the repository root, then write the trial table that granflow shear reads:
#   granflow sweep configs/sweeps/shear_cell_yl2.yaml
#   python -m granflow.studies.shear_cell table runs/sweeps/shear_cell_yl2/summary.csv \
#       runs/shear_cell/sim_yield_locus_0mms_YL2.csv --v-peak 0
#   granflow shear runs/shear_cell/
# Vibrated loci (method B): add to fixed: wall_drivers.0.v_peak and wall_drivers.1.v_peak
# (m/s, the same value: the whole cell vibrates), and give the table that v_peak.
base: ../shear_cell/trial_yl2.yaml
mode: zip
parameters:
  wall_drivers.0.stages.2.stress: [3352.0, 2514.0, 1813.0, 1533.0]
  wall_drivers.0.stages.3.stress: [3352.0, 2514.0, 1813.0, 1533.0]
seeds: [1, 2]
seed_key: pack.seed
fixed:
  wall_drivers.0.v_peak: 0.0
  wall_drivers.1.v_peak: 0.0
outputs: [shear_cell.sigma_pre, shear_cell.tau_pre, shear_cell.sigma, shear_cell.tau_peak,
          shear_cell.tau_end, shear_cell.rho_b, shear_cell.porosity, shear_cell.slip_lid,
          shear_cell.slip_base, run.steps]
plot: {timeseries: shear_cell, column: tau, x: t}
directory: runs/sweeps/shear_cell_yl2
cache_dir: runs/sweeps/.cache_shear_cell   # one compile for all the shear-cell sweeps
threads_per_worker: 1
retries: 1
