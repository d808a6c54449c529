# Small version of ../discharge_local_0.7.yaml (run small/fill.yaml first).
extends: discharge.yaml
title: "small hopper: discharge, local damping 0.7"
damping:
  - {kind: local, alpha: 0.7}
  - {kind: viscous, beta_n: 0.2, beta_s: 0.0}
output: {path: ../../../runs/hopper/small/discharge_local_0.7.h5}
