# A flat-bottomed cylindrical silo (inner diameter 50 mm = 10 d) filled with ~2,000 spheres of
# d = 5 mm poured at random, settled, then discharged through a central circular orifice of
# D = 20 mm (4 d) when the plug under it is removed at t = 0.35 s. The mass flow rate through
# the floor plane is measured by the flow diagnostic; benchmarks/beverloo3d.py runs several
# orifices and fits Beverloo's law W = C rho_b sqrt(g) (D - k d)^(5/2).
# Run: granflow run configs/silo3d/flat_bottom.yaml -o runs/silo3d.h5
title: 3D flat-bottomed silo, orifice 4 d
dimension: 3
gravity: [0, 0, -9.81]
domain: {sink_z: -0.03}
materials:
  bead: {density: 2500, friction: 0.5, kn: 5.0e4, kt: 5.0e4}
  steel: {friction: 0.5, kn: 5.0e4, kt: 5.0e4}
contact:
  normal: {kind: hooke}
  damping: {kind: viscous, beta_n: 0.3}
  tangential: {kind: linear_history}
  rolling: {kind: epsd, mu_r: 0.05}
pack:
  region: {kind: cylinder, base: [0, 0, 0.003], radius: 0.0245, height: 0.3}
  radius: {kind: uniform, lo: 0.00225, hi: 0.00275}
  count: 2000
  material: bead
  seed: 1
walls:
  - {id: shell, cylinder: {point: [0, 0, 0.15], axis: [0, 0, 1], radius: 0.025, length: 0.3},
     material: steel}
  - {id: floor, annulus: {centre: [0, 0, 0], normal: [0, 0, 1], inner_radius: 0.01,
                          outer_radius: 0.025}, material: steel}
  - {id: plug, annulus: {centre: [0, 0, 0], normal: [0, 0, 1], inner_radius: 0.0,
                         outer_radius: 0.0101}, material: steel, remove_at: 0.35}
integration: {dt: 1.0e-5, duration: 1.0}
diagnostics:
  - {kind: flow, line_y: -0.005, every: 0.01}
  - {kind: snapshots, every: 0.05}
