# Small version of ../discharge_pulsed.yaml (run small/fill.yaml first).
extends: discharge.yaml
title: "small hopper: discharge, pulsed insert vibration (0.1 s on, 0.1 s off, 50 Hz)"
wall_drivers:
  - {kind: pulsed, walls: [insert], frequency: 50.0, v_peak: 0.01, direction: [1.0, 0.0],
     t_on: 0.1, t_off: 0.1}
output: {path: ../../../runs/hopper/small/discharge_pulsed.h5}
