# The half hopper's discharge (run fill_half.yaml first): as discharge.yaml (Bo = 20, no
# vibration) on x >= 0 with the frictionless symmetry wall on the axis; the arch is looked for
# between the symmetry wall (or the insert) and the right wall. Its particles discharged
# compare with half of the full small hopper's (docs/studies/cohesive-hopper.md).
extends: discharge.yaml
title: "small cohesive half hopper: discharge, no vibration (Bo = 20)"
geometry: {half: true, symmetry_material: symmetry}
materials:
  symmetry: {friction: 0.0, k1: 5.0e6, k2: 1.0e7, kc: 0.0, ks: 1.0e7}
start_from: {checkpoint: ../../../../runs/hopper/cohesive/small/fill_half.checkpoint.h5}
diagnostics:
  - {kind: flow, line_y: 0.0, every: 1.0e-3, stop_when_empty: true, stop_when_idle: 0.3}
  - {kind: arching, line_y: 0.0, every: 5.0e-3, rate_threshold: 10.0, window: 0.1,
     abutments: [[symmetry, right], [insert, right]], pictures: true}
  - {kind: pictures, every: 0.05, colour_by: layer, layers: 10}
output: {path: ../../../../runs/hopper/cohesive/small/discharge_half.h5}
