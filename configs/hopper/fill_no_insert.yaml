# The hopper without the flow-promoting insert (thesis: "much faster discharge"): its own fill.
extends: fill.yaml
title: "hopper without insert: fill and settle"
geometry: {kind: hopper, insert: false, baffle: false}
generate: {exclude: []}
diagnostics:
  - {kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05, every: 1.0e-3}
  - {kind: porosity, region: vessel, every: 5.0e-3}
  - {kind: wall_forces, walls: [vessel, lid, bottom], every: 1.0e-3}
  - {kind: pictures, every: 0.05, colour_by: layer, layers: 10}
output: {path: ../../runs/hopper/fill_no_insert.h5}
