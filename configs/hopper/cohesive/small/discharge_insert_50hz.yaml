# Small version of ../discharge_insert_50hz.yaml.
extends: discharge.yaml
title: "small cohesive hopper: discharge, insert vibrated at 50 Hz, v_peak 0.1 m/s (Bo = 20)"
wall_drivers:
  - {kind: sinusoidal, walls: [insert], frequency: 50.0, v_peak: 0.1, direction: [1.0, 0.0]}
output: {path: ../../../../runs/hopper/cohesive/small/discharge_insert_50hz.h5}
