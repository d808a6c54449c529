# Thesis example case 1 (singleball.DAT): a ball of volume 1 m^3 (d = 1.24076 m, mass 1 kg)
# rests on a wall under gravity 10 m/s^2, spin fixed, and is dragged at vx = 1 m/s for 1e4 steps
# of 1e-4 s (slip 1 m). Expected friction work E_f = min(mu_p, mu_w) * m * g * slip.
# Vary the friction: granflow run ... --set materials.ball.friction=0.3
title: "thesis case 1: friction energy of a dragged ball"
gravity: [0.0, -10.0]
materials:
  ball: {density: 1.0, friction: 0.5, kn: 1.0e8, ks: 1.0e8}
  wall: {friction: 1.0, kn: 1.0e8, ks: 1.0e8}
particles:
  # centre at the equilibrium height: R - m g / k_contact (k_contact = 5e7 N/m in series)
  - {x: 0.0, y: 0.6203798, radius: 0.62038, material: ball, vx: 1.0, fix: [vx, spin]}
walls:
  - {id: floor, points: [[-5.0, 0.0], [5.0, 0.0]], material: wall}
contact_model: {kind: hooke}
# the ball sits at its static overlap: a small normal dashpot removes the residual bounce
damping:
  - {kind: viscous, beta_n: 0.5}
integration: {dt: 1.0e-4, steps: 10000}
diagnostics:
  - {kind: energy, every_steps: 100}
  - {kind: timeseries, quantities: [particle.0.x, particle.0.y, particle.0.vx]}
checks:
  - label: "E_f = min(mu_p, mu_w) m g slip"
    measured: energy.slip
    expected: "min(materials.ball.friction, materials.wall.friction) * derived.mass[0] * abs(gravity[1]) * particles[0].vx * derived.duration"
    rtol: 0.01
