# A 3D pour: 2,000 glass beads (radii 2.5-3.5 mm) dropped at random into a periodic box onto a
# floor, settling under gravity. Hertz-Mindlin with Tsuji damping (restitution 0.8), rolling
# resistance (EPSD), sub-model slots (docs/physics.md). Run: granflow run configs/bed3d/pour.yaml
title: 3D pour of glass beads onto a floor
dimension: 3
gravity: [0, 0, -9.81]
domain:
  periodic_x: [0, 0.06]
  periodic_y: [0, 0.06]
materials:
  glass: {density: 2500, friction: 0.4, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
contact:
  normal: {kind: hertz}
  damping: {kind: tsuji, restitution: 0.8}
  tangential: {kind: mindlin}
  rolling: {kind: epsd, mu_r: 0.05}
pack:
  region: {kind: box, lo: [0, 0, 0.002], hi: [0.06, 0.06, 0.2]}
  radius: {kind: uniform, lo: 0.0025, hi: 0.0035}
  count: 2000
  material: glass
  seed: 1
walls:
  - {id: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: glass}
integration: {dt: 5.0e-6, duration: 0.25}
diagnostics:
  - {kind: energy}
  - {kind: snapshots, every: 0.025}
