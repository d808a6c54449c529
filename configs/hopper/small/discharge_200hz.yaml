# Small version of ../discharge_200hz.yaml (run small/fill.yaml first).
extends: discharge.yaml
title: "small hopper: discharge, insert vibrated at 200 Hz, v_peak 5 mm/s"
wall_drivers:
  - {kind: sinusoidal, walls: [insert], frequency: 200.0, v_peak: 0.005, direction: [1.0, 0.0]}
output: {path: ../../../runs/hopper/small/discharge_200hz.h5}
