# Discharge of the cohesive hopper without vibration (as ../discharge.yaml, 2empty.DAT): the
# bottom wall is removed at t = 0; `arching` watches the outlet: an arch is declared when fewer
# than rate_threshold particles per second cross y = 0 for `window` seconds, and its particles
# and span are found from the contact network (docs/studies/cohesive-hopper.md). The run stops
# once no particle has crossed the outlet for 0.3 s (flow's stop_when_idle) or the hopper is empty.
#   granflow run configs/hopper/cohesive/fill.yaml      # once
#   granflow run configs/hopper/cohesive/discharge.yaml
extends: _base.yaml
title: "cohesive hopper: discharge, no vibration (Bo = 20)"
start_from: {checkpoint: ../../../runs/hopper/cohesive/fill.checkpoint.h5}
domain: {sink_y: -0.1}
events:
  - {at: 0.0, remove: [bottom]}
integration: {dt: 2.5e-7, duration: 1.0}
diagnostics:
  - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
  - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 20.0, window: 0.1,
     abutments: [[left, baffle], [baffle, right], [left, right], [left, insert],
                 [insert, right]],
     pictures: true}
  - {kind: pictures, every: 0.05, colour_by: layer, layers: 10}
output: {path: ../../../runs/hopper/cohesive/discharge.h5}
