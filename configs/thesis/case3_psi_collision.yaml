# Thesis example case 3 (Psi_1-Psi_2 study, thesis section 4.5.4, Appendix 10): two balls
# d = 1 m, density 1, particle kn = ks = 1e8 N/m, spins fixed, +-50 m/s along x; ball 0 is
# offset by y_1 (0 .. 0.99) so the collision grows more grazing. The balls start 1 mm short of
# touching (the thesis starts them 2 m apart: same collision, fewer steps); x = +-(sqrt(1 -
# y_1^2) + 1e-3)/2. Vary: --set particles.0.y=0.9 --set particles.0.x=-0.2185 ...; the verify
# command (granflow verify thesis-ch4) sweeps y_1 and the friction / spring / damping variants
# of thesis Tables A14-A28 from this file.
title: "thesis case 3: oblique collision, Psi_1 vs Psi_2"
materials:
  ball: {density: 1.0, friction: 1.0, kn: 1.0e8, ks: 1.0e8}
particles:
  - {x: -0.43351, y: 0.5, radius: 0.5, material: ball, vx: 50.0, fix: [spin]}
  - {x: 0.43351, y: 0.0, radius: 0.5, material: ball, vx: -50.0, fix: [spin]}
contact_model: {kind: hooke}
damping: []
integration: {dt: 1.0e-6, duration: 1.2e-3}
diagnostics:
  - {kind: collisions}
