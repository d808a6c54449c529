# Small version of ../discharge_friction_0.1.yaml (run small/fill.yaml first).
extends: discharge.yaml
title: "small hopper: discharge, particle friction 0.1"
materials:
  powder: {friction: 0.1}
output: {path: ../../../runs/hopper/small/discharge_friction_0.1.h5}
