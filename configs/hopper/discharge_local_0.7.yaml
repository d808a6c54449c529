# Chapter 5 damping study: strong local damping (alpha = 0.7, the thesis' first stable choice).
extends: discharge.yaml
title: "hopper: discharge, local damping 0.7"
damping:
  - {kind: local, alpha: 0.7}
  - {kind: viscous, beta_n: 0.2, beta_s: 0.0}
output: {path: ../../runs/hopper/discharge_local_0.7.h5}
