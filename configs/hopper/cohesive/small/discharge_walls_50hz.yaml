# Small version of ../discharge_walls_50hz.yaml.
extends: discharge.yaml
title: "small cohesive hopper: discharge, walls vibrated at 50 Hz, v_peak 0.1 m/s (Bo = 20)"
wall_drivers:
  - {kind: sinusoidal, walls: [vessel], frequency: 50.0, v_peak: 0.1, direction: [1.0, 0.0]}
output: {path: ../../../../runs/hopper/cohesive/small/discharge_walls_50hz.h5}
