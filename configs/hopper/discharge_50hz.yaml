# Vibrated discharge as 2empty.DAT prescribes it: the insert (triangle and baffle) moves
# horizontally with v = v_peak cos(omega t), f = 50 Hz, v_peak = 0.01 m/s (x_peak = 32 um).
extends: discharge.yaml
title: "hopper: discharge, insert vibrated at 50 Hz, v_peak 0.01 m/s"
wall_drivers:
  - {kind: sinusoidal, walls: [insert], frequency: 50.0, v_peak: 0.01, direction: [1.0, 0.0]}
output: {path: ../../runs/hopper/discharge_50hz.h5}
