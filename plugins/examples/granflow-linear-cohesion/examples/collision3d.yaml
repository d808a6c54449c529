# Two cohesive spheres meet head-on in 3D (the slot form of the law); the law is conservative,
# so the pair comes apart at its approach speed. Run: granflow run examples/collision3d.yaml
title: linear cohesion, 3D head-on
dimension: 3
materials:
  bead: {density: 2500, friction: 0.0, kn: 2.0e6, cohesion: 1.0e-3, range: 1.0e-4, kt: 2.0e6}
contact:
  normal: {kind: linear_cohesion}
  tangential: {kind: linear_history}
  lever_arm: contact_point  # LAMMPS' lever (the conformance suite's collisions use it too)
particles:
  - {x: -0.0102, y: 0, z: 0, radius: 0.01, material: bead, vx: 0.2}
  - {x: 0.0102, y: 0, z: 0, radius: 0.01, material: bead, vx: -0.2}
gravity: [0, 0, 0]
integration: {dt: 2.0e-7, duration: 2.0e-3}
checks:
  - label: speed after the collision equals the approach speed (elastic law)
    measured: final.particle.1.vx
    expected: "0.2"
    rtol: 1.0e-3
