# Pulsed insert vibration (thesis 6.3): bursts of 0.1 s at 50 Hz, v_peak = 0.1 m/s, idle 0.1 s.
extends: discharge.yaml
title: "cohesive hopper: discharge, pulsed insert vibration (0.1 s on / 0.1 s off, Bo = 20)"
wall_drivers:
  - {kind: pulsed, walls: [insert], frequency: 50.0, v_peak: 0.1, direction: [1.0, 0.0],
     t_on: 0.1, t_off: 0.1}
output: {path: ../../../runs/hopper/cohesive/discharge_insert_pulsed.h5}
