# The cohesive hopper (issue 16): the vessel, insert and baffle of thesis chapter 5 with the
# thesis' particle density, friction and damping, but the Luding elasto-plastic adhesive law
# (docs/models/luding.md) instead of the linear spring, so that the powder can arch.
#
# Cohesion is set by the granular Bond number Bo = f0 / (m g): the constant attraction f0 of a
# contact over the weight of a particle of mean mass m (PFC2D's sphere mass, density 723.25
# kg/m^3). Full size (radii 4-6 mm): m = 3.94e-4 kg, m g = 3.86e-3 N, so f0 = Bo x 3.86e-3 N;
# this file's f0 = 0.0772 N is Bo = 20. Range studied: Bo = 0 (no cohesion, the control) to 50.
# The adhesive stiffness kc is 0, so that f0 is all the cohesion and Bo measures it: with
# kc > 0 a contact's pull-off grows by kc delta_min, about kc / k1 x (k2 - k1) / (k2 + kc) of
# the largest force the contact carried, and the radius expansion of the fill presses contacts
# far harder than the bed's weight does (small hopper, kc = k1 / 10, f0 = 0: the outlet arched
# after 16 particles; with kc = 0 it flows).
# The Luding stiffnesses keep the thesis' contact time: k2 = ks = 1e8 N/m (k_n of Table 7),
# loading k1 = k2 / 2 (plastic flattening).
# Not run on its own (leading underscore): fill.yaml and the discharges extend it.
gravity: [0.0, -9.81]
materials:
  powder: {density: 723.25, friction: 0.3, k1: 5.0e7, k2: 1.0e8, kc: 0.0, ks: 1.0e8}
  wall: {friction: 0.3, k1: 5.0e7, k2: 1.0e8, kc: 0.0, ks: 1.0e8}
geometry: {kind: hopper}   # thesis defaults: insert and baffle on, lid and bottom wall
contact_model: {kind: luding, f0: 0.0772}
damping:
  - {kind: local, alpha: 0.2}
  - {kind: viscous, beta_n: 0.2, beta_s: 0.0}
