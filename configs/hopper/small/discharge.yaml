# Small version of ../discharge.yaml (run small/fill.yaml first).
extends: ../discharge.yaml
title: "small hopper: discharge"
materials:
  powder: {kn: 1.0e7, ks: 1.0e7}
  wall: {kn: 1.0e7, ks: 1.0e7}
start_from: {checkpoint: ../../../runs/hopper/small/fill.checkpoint.h5}
integration: {dt: 3.0e-6, duration: 2.0}
output: {path: ../../../runs/hopper/small/discharge.h5}
