# The thesis' vibrated hopper (chapter 5, scripts 0load.DAT and 2empty.DAT), shared by every
# hopper config here: the vessel and flow-promoting insert of EXPERIMENTS.md, the particle and
# wall properties of thesis Table 7 (k_n = k_s = 1e8 N/m, friction 0.3, density 723.25 kg/m^3,
# PFC2D's sphere mass), local damping 0.2 and normal viscous damping 0.2, dt = 2.5e-7 s.
# Not run on its own (a leading underscore marks a config fragment): fill.yaml and
# discharge.yaml extend it.
gravity: [0.0, -9.81]
materials:
  powder: {density: 723.25, friction: 0.3, kn: 1.0e8, ks: 1.0e8}
  wall: {friction: 0.3, kn: 1.0e8, ks: 1.0e8}
geometry: {kind: hopper}   # thesis defaults: insert and baffle on, lid and bottom wall
contact_model: {kind: hooke}
damping:
  - {kind: local, alpha: 0.2}
  - {kind: viscous, beta_n: 0.2, beta_s: 0.0}
