# Thesis example case 5 (section 4.5.7): head-on collision of two balls d = 1 m, density 1,
# particle kn = ks = 1e8 N/m (contact 5e7), spins fixed, +-50 m/s, dt = 1e-6 s, PFC local
# damping alpha and nothing else. The thesis found no closed form; granflow's (see
# docs/validation/local-damping.md): loading runs on k (1 + alpha), unloading on k (1 - alpha),
#   e_n = sqrt((1 - alpha)/(1 + alpha)),  t_c = pi/2 sqrt(m/k) (1/sqrt(1 + alpha) + 1/sqrt(1 - alpha)).
# Vary: --set damping.0.alpha=0.8
title: "thesis case 5: head-on collision with local damping"
materials:
  ball: {density: 1.0, friction: 0.0, kn: 1.0e8, ks: 1.0e8}
particles:
  - {x: -0.5005, y: 0.0, radius: 0.5, material: ball, vx: 50.0, fix: [spin]}
  - {x: 0.5005, y: 0.0, radius: 0.5, material: ball, vx: -50.0, fix: [spin]}
contact_model: {kind: hooke}
damping:
  - {kind: local, alpha: 0.4}
integration: {dt: 1.0e-6, duration: 1.0e-3}
diagnostics:
  - {kind: collisions}
checks:
  - label: "e_n = sqrt((1 - alpha)/(1 + alpha))"
    measured: collisions.0.e_n
    expected: "local_damping_collision(series(materials.ball.kn, materials.ball.kn), reduced_mass(derived.mass[0], derived.mass[1]), damping[0].alpha)['e_n']"
    atol: 0.002
  - label: "t_c = pi/2 sqrt(m/k) (1/sqrt(1 + alpha) + 1/sqrt(1 - alpha))"
    measured: collisions.0.t_c
    expected: "local_damping_collision(series(materials.ball.kn, materials.ball.kn), reduced_mass(derived.mass[0], derived.mass[1]), damping[0].alpha)['t_c']"
    rtol: 0.02
