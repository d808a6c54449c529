# Small version of ../discharge_insert_pulsed.yaml.
extends: discharge.yaml
title: "small cohesive hopper: discharge, pulsed insert vibration (0.1 s on / 0.1 s off, Bo = 20)"
wall_drivers:
  - {kind: pulsed, walls: [insert], frequency: 50.0, v_peak: 0.1, direction: [1.0, 0.0],
     t_on: 0.1, t_off: 0.1}
output: {path: ../../../../runs/hopper/cohesive/small/discharge_insert_pulsed.h5}
