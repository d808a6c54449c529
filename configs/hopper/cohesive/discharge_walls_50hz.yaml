# Variant: the vessel walls vibrated instead of the insert (50 Hz, v_peak = 0.1 m/s).
extends: discharge.yaml
title: "cohesive hopper: discharge, walls vibrated at 50 Hz, v_peak 0.1 m/s (Bo = 20)"
wall_drivers:
  - {kind: sinusoidal, walls: [vessel], frequency: 50.0, v_peak: 0.1, direction: [1.0, 0.0]}
output: {path: ../../../runs/hopper/cohesive/discharge_walls_50hz.h5}
