# A conical hopper under a cylindrical section (inner diameter 50 mm = 10 d), filled with ~2,000
# spheres of d = 5 mm poured at random, settled, then discharged through its circular outlet of
# D = 30 mm (6 d) at the cone's apex end when the plug under it is removed at t = 0.35 s. The
# cone narrows from 50 mm to the outlet over 40 mm (half-angle 14 degrees from the vertical:
# mass flow for a smooth wall). The flow diagnostic measures the discharge through z = -5 mm.
# Run: granflow run configs/silo3d/conical_hopper.yaml -o runs/hopper3d.h5
title: 3D conical hopper, outlet 6 d
dimension: 3
gravity: [0, 0, -9.81]
domain: {sink_z: -0.03}
materials:
  bead: {density: 2500, friction: 0.5, kn: 5.0e4, kt: 5.0e4}
  steel: {friction: 0.3, kn: 5.0e4, kt: 5.0e4}
contact:
  normal: {kind: hooke}
  damping: {kind: viscous, beta_n: 0.3}
  tangential: {kind: linear_history}
  rolling: {kind: epsd, mu_r: 0.05}
pack:
  region: {kind: cylinder, base: [0, 0, 0.045], radius: 0.0245, height: 0.3}
  radius: {kind: uniform, lo: 0.00225, hi: 0.00275}
  count: 2000
  material: bead
  seed: 1
walls:
  - {id: shell, cylinder: {point: [0, 0, 0.19], axis: [0, 0, 1], radius: 0.025, length: 0.3},
     material: steel}
  - {id: cone, cone: {point: [0, 0, 0], axis: [0, 0, 1], length: 0.04, radius_start: 0.015,
                      radius_end: 0.025}, material: steel}
  - {id: plug, annulus: {centre: [0, 0, 0], normal: [0, 0, 1], inner_radius: 0.0,
                         outer_radius: 0.0151}, material: steel, remove_at: 0.35}
integration: {dt: 1.0e-5, duration: 1.0}
diagnostics:
  - {kind: flow, line_y: -0.005, every: 0.01}
  - {kind: snapshots, every: 0.05}
