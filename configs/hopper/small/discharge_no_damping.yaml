# Small version of ../discharge_no_damping.yaml (run small/fill.yaml first).
extends: discharge.yaml
title: "small hopper: discharge, beta_n = 0"
damping:
  - {kind: local, alpha: 0.2}
output: {path: ../../../runs/hopper/small/discharge_no_damping.h5}
