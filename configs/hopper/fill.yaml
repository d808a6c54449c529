# Fill and settle the full-size hopper (0load.DAT): about 9,500 disks with radii uniform in
# [4, 6] mm are placed at 1/1.5 of their size inside the vessel and outside the insert and
# baffle, expanded to porosity 0.20 (thesis Eqs. 5.1-5.9), then cycled until the mean
# unbalanced-force ratio is below 1e-2 (PFC's SOLVE) or 0.5 s have passed.
# min_time: in a closed vessel the expanded packing is nearly balanced at once (the ratio is
# below 1e-2 after a few ms, which is why the thesis' loading "ended after 0.59e-3 s" with
# overlaps left); 0.05 s of cycling first lets the expansion transients die out.
# The final state (runs/hopper/fill.checkpoint.h5) is where every discharge starts.
#   granflow run configs/hopper/fill.yaml
extends: _base.yaml
title: "hopper: fill and settle (thesis 0load.DAT)"
generate:
  region: vessel
  exclude: [insert, baffle]
  radius: {kind: uniform, lo: 0.004, hi: 0.006}
  porosity: 0.20
  seed: 1
  material: powder
integration: {dt: 2.5e-7, duration: 0.5}
diagnostics:
  - {kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05, every: 1.0e-3}
  - {kind: porosity, region: vessel, exclude: [insert], every: 5.0e-3}
  - {kind: wall_forces, walls: [vessel, insert, lid, bottom], every: 1.0e-3}
  - {kind: pictures, every: 0.05, colour_by: layer, layers: 10}
output: {path: ../../runs/hopper/fill.h5}
