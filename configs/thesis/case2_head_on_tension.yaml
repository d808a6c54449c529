# Thesis example case 2 (TwoBalls4.DAT): two balls d = 1 m, centres 2 m apart, +-50 m/s
# head-on, dt = 1e-6 s, particle kn = ks = 1e8 N/m (contact kn = 5e7), density 1, spins fixed,
# normal viscous damping beta_n, tension allowed. Expected (docs/physics.md, damped oscillator):
# e_n = exp(-pi eta / omega), t_c = pi / omega.  Vary: --set damping.0.beta_n=0.5
title: "thesis case 2: head-on collision, normal dashpot, tension allowed"
materials:
  ball: {density: 1.0, friction: 0.0, kn: 1.0e8, ks: 1.0e8}
particles:
  - {x: -1.0, y: 0.0, radius: 0.5, material: ball, vx: 50.0, fix: [spin]}
  - {x: 1.0, y: 0.0, radius: 0.5, material: ball, vx: -50.0, fix: [spin]}
contact_model: {kind: hooke}
damping:
  - {kind: viscous, beta_n: 0.3, notension: false}
integration: {dt: 1.0e-6, duration: 0.0205}
diagnostics:
  - {kind: collisions}
  - {kind: energy, every_steps: 10}
checks:
  - label: "e_n (damped oscillator)"
    measured: collisions.0.e_n
    expected: "hooke_dashpot_collision(series(materials.ball.kn, materials.ball.kn), reduced_mass(derived.mass[0], derived.mass[1]), damping[0].beta_n, not damping[0].notension)['e_n']"
    atol: 0.003
  - label: "t_c = pi / omega"
    measured: collisions.0.t_c
    expected: "hooke_dashpot_collision(series(materials.ball.kn, materials.ball.kn), reduced_mass(derived.mass[0], derived.mass[1]), damping[0].beta_n, not damping[0].notension)['t_c']"
    rtol: 0.01
