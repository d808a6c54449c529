# The half-hopper symmetry variant of fill.yaml (thesis section 6.3): only x >= 0 is modelled,
# closed on the axis x = 0 by a frictionless symmetry wall (material `symmetry`: friction 0;
# the baffle, which lies on the axis, is dropped), about half the disks. Compare its discharge
# (discharge_half.yaml) with half of the full small hopper's.
#   granflow run configs/hopper/cohesive/small/fill_half.yaml
extends: fill.yaml
title: "small cohesive half hopper: fill and settle (symmetry wall on x = 0, f0 = 0)"
geometry: {half: true, symmetry_material: symmetry}
materials:
  symmetry: {friction: 0.0, k1: 5.0e6, k2: 1.0e7, kc: 0.0, ks: 1.0e7}
generate: {exclude: [insert]}
output: {path: ../../../../runs/hopper/cohesive/small/fill_half.h5}
