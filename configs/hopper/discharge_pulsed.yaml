# Pulsed vibration (thesis 6.3; industry vibrates 20-30 s, idles 30-120 s): bursts of 0.1 s at
# 50 Hz, v_peak 0.01 m/s, idle 0.1 s, each burst starting at the same phase. The bursts are
# whole periods (5 at 50 Hz), so the insert returns to its place after each one.
extends: discharge.yaml
title: "hopper: discharge, pulsed insert vibration (0.1 s on, 0.1 s off, 50 Hz)"
wall_drivers:
  - {kind: pulsed, walls: [insert], frequency: 50.0, v_peak: 0.01, direction: [1.0, 0.0],
     t_on: 0.1, t_off: 0.1}
output: {path: ../../runs/hopper/discharge_pulsed.h5}
