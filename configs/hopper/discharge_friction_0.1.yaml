# Chapter 5 friction study (Fig. 62): particle friction 0.1 instead of 0.3, from the same
# loaded state (the saved shear forces are capped by the new Coulomb limit at the first step).
# Vary further with --set materials.powder.friction=0.5
extends: discharge.yaml
title: "hopper: discharge, particle friction 0.1"
materials:
  powder: {friction: 0.1}
output: {path: ../../runs/hopper/discharge_friction_0.1.h5}
