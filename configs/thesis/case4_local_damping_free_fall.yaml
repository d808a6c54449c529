# Thesis example case 4 (l_damp.DAT): a single ball d = 1 m falls freely under gravity 10 m/s^2
# with PFC local damping alpha, dt = 1e-6 s, 5000 steps. While force and velocity point the same
# way, local damping scales the force by (1 - alpha): v(t) = (1 - alpha) g t.
# Vary: --set damping.0.alpha=0.5
title: "thesis case 4: free fall with local damping"
gravity: [0.0, -10.0]
materials:
  ball: {density: 1.0, friction: 0.0, kn: 1.0e8, ks: 1.0e8}
particles:
  - {x: 0.0, y: 0.0, radius: 0.5, material: ball, fix: [spin]}
contact_model: {kind: hooke}
damping:
  - {kind: local, alpha: 0.2}
integration: {dt: 1.0e-6, steps: 5000}
diagnostics:
  - {kind: timeseries, every_steps: 50, quantities: [particle.0.y, particle.0.vy]}
checks:
  - label: "v = (1 - alpha) g t"
    measured: final.particle.0.vy
    expected: "-(1 - damping[0].alpha) * abs(gravity[1]) * derived.duration"
    rtol: 0.005
