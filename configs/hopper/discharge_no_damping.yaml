# Chapter 5 damping study: no normal viscous damping (beta_n = 0), local damping 0.2 (Fig. 58:
# the thesis found a slower discharge than with beta_n = 0.2).
extends: discharge.yaml
title: "hopper: discharge, beta_n = 0"
damping:
  - {kind: local, alpha: 0.2}
output: {path: ../../runs/hopper/discharge_no_damping.h5}
