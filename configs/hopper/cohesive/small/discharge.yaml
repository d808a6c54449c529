# Small version of ../discharge.yaml (run small/fill.yaml first): Bo = 20, f0 = 20 x 0.1043 N.
# Vary the cohesion with --set contact_model.f0=... (Bo x 0.1043 N).
extends: ../discharge.yaml
title: "small cohesive hopper: discharge, no vibration (Bo = 20)"
materials:
  powder: {k1: 5.0e6, k2: 1.0e7, kc: 0.0, ks: 1.0e7}
  wall: {k1: 5.0e6, k2: 1.0e7, kc: 0.0, ks: 1.0e7}
contact_model: {f0: 2.086}
start_from: {checkpoint: ../../../../runs/hopper/cohesive/small/fill.checkpoint.h5}
integration: {dt: 3.0e-6, duration: 1.0}
output: {path: ../../../../runs/hopper/cohesive/small/discharge.h5}
