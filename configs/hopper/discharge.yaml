# Discharge of the filled hopper (2empty.DAT): start from the settled state saved by fill.yaml,
# delete the bottom wall at t = 0 and count the particles falling below the outlet (y = 0)
# every 1e-3 s (number flow); 0.1 m below the outlet particles leave the simulation. Pictures coloured by initial-height layer (core flow around the
# insert shows as bent layers) every 0.02 s, with a GIF at the end.
#   granflow run configs/hopper/fill.yaml        # once
#   granflow run configs/hopper/discharge.yaml   # every variant starts from the same state
extends: _base.yaml
title: "hopper: discharge (thesis 2empty.DAT)"
start_from: {checkpoint: ../../runs/hopper/fill.checkpoint.h5}
# particles 0.1 m below the outlet leave the simulation (2empty.DAT's remove_balls); they were
# counted by the flow diagnostic when they crossed y = 0
domain: {sink_y: -0.1}
events:
  - {at: 0.0, remove: [bottom]}
integration: {dt: 2.5e-7, duration: 1.0}
diagnostics:
  - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true}
  - {kind: wall_forces, walls: [vessel, insert], every: 1.0e-3}
  - {kind: pictures, every: 0.02, colour_by: layer, layers: 10, animation: gif}
  - {kind: snapshots, every: 0.1}
output: {path: ../../runs/hopper/discharge.h5}
