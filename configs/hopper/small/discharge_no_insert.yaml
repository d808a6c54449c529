# Small version of ../discharge_no_insert.yaml (run small/fill_no_insert.yaml first).
extends: ../discharge_no_insert.yaml
title: "small hopper without insert: discharge"
materials:
  powder: {kn: 1.0e7, ks: 1.0e7}
  wall: {kn: 1.0e7, ks: 1.0e7}
start_from: {checkpoint: ../../../runs/hopper/small/fill_no_insert.checkpoint.h5}
integration: {dt: 3.0e-6, duration: 5.0}
output: {path: ../../../runs/hopper/small/discharge_no_insert.h5}
