# Vibrated discharge as the thesis' text reports it (Figure 63): 200 Hz, v_peak 5 mm/s.
extends: discharge.yaml
title: "hopper: discharge, insert vibrated at 200 Hz, v_peak 5 mm/s"
wall_drivers:
  - {kind: sinusoidal, walls: [insert], frequency: 200.0, v_peak: 0.005, direction: [1.0, 0.0]}
output: {path: ../../runs/hopper/discharge_200hz.h5}
