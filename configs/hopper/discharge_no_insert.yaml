# Discharge of the hopper without the insert (run fill_no_insert.yaml first).
extends: discharge.yaml
title: "hopper without insert: discharge"
geometry: {kind: hopper, insert: false, baffle: false}
start_from: {checkpoint: ../../runs/hopper/fill_no_insert.checkpoint.h5}
diagnostics:
  - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true}
  - {kind: wall_forces, walls: [vessel], every: 1.0e-3}
  - {kind: pictures, every: 0.02, colour_by: layer, layers: 10, animation: gif}
  - {kind: snapshots, every: 0.1}
output: {path: ../../runs/hopper/discharge_no_insert.h5}
