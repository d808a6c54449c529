# Two cohesive disks meet head-on in 2D; the law is conservative, so the pair comes apart at
# its approach speed, after an overlap as long as the closed form says
# (granflow_linear_cohesion.model.head_on). The same collision in 3D: collision3d.yaml.
# Run: granflow run examples/collision2d.yaml
title: linear cohesion, 2D head-on
dimension: 2
materials:
  grain: {density: 2500.0, friction: 0.0, kn: 1.0e6, kt: 8.0e5, cohesion: 2.0, range: 1.0e-4}
contact:
  normal: {kind: linear_cohesion}
  tangential: {kind: linear_history}
  lever_arm: contact_point  # LAMMPS' lever (the conformance suite's collisions use it too)
particles:
  - {x: -0.0102, y: 0.0, radius: 0.01, material: grain, vx: 0.25}
  - {x: 0.0102, y: 0.0, radius: 0.01, material: grain, vx: -0.25}
gravity: [0, 0]
integration: {dt: 2.0e-7, duration: 2.0e-3}
diagnostics:
  - {kind: collisions}
checks:
  - label: speed after the collision equals the approach speed (elastic law)
    measured: final.particle.1.vx
    expected: "0.25"
    rtol: 1.0e-3
  - label: "contact duration in the range (closed form, model.head_on)"
    measured: collisions.0.t_c
    # 2 asinh(kappa d_c / v0) / kappa + (pi + 2 atan2(f0 / kn, v1 / w)) / w, with
    # kappa = sqrt(f0 / (m d_c)), w = sqrt(kn / m), v1 = sqrt(v0^2 + f0 d_c / m), m reduced
    expected: >-
      2 * log(sqrt(materials.grain.cohesion * materials.grain.range / reduced_mass(derived.mass[0], derived.mass[1])) / (particles[0].vx - particles[1].vx)
      + sqrt(materials.grain.cohesion * materials.grain.range / reduced_mass(derived.mass[0], derived.mass[1]) / (particles[0].vx - particles[1].vx)**2 + 1))
      / sqrt(materials.grain.cohesion / (reduced_mass(derived.mass[0], derived.mass[1]) * materials.grain.range))
      + (pi + 2 * atan2(materials.grain.cohesion / series(materials.grain.kn, materials.grain.kn),
      sqrt(((particles[0].vx - particles[1].vx)**2 + materials.grain.cohesion * materials.grain.range / reduced_mass(derived.mass[0], derived.mass[1]))
      / series(materials.grain.kn, materials.grain.kn) * reduced_mass(derived.mass[0], derived.mass[1]))))
      / sqrt(series(materials.grain.kn, materials.grain.kn) / reduced_mass(derived.mass[0], derived.mass[1]))
    rtol: 1.0e-3
