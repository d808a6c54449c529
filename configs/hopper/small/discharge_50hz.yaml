# Small version of ../discharge_50hz.yaml (run small/fill.yaml first).
extends: discharge.yaml
title: "small hopper: discharge, insert vibrated at 50 Hz, v_peak 0.01 m/s"
wall_drivers:
  - {kind: sinusoidal, walls: [insert], frequency: 50.0, v_peak: 0.01, direction: [1.0, 0.0]}
output: {path: ../../../runs/hopper/small/discharge_50hz.h5}
