# The cohesive discharge with the insert (cone and baffle) vibrated horizontally:
# 50 Hz, v_peak = 0.1 m/s (x_peak = 0.32 mm, peak acceleration Gamma = 2 pi f v_peak / g = 3.2).
extends: discharge.yaml
title: "cohesive hopper: discharge, insert vibrated at 50 Hz, v_peak 0.1 m/s (Bo = 20)"
wall_drivers:
  - {kind: sinusoidal, walls: [insert], frequency: 50.0, v_peak: 0.1, direction: [1.0, 0.0]}
output: {path: ../../../runs/hopper/cohesive/discharge_insert_50hz.h5}
