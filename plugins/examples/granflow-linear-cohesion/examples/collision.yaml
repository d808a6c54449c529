title: two cohesive balls, head-on
# the law as sub-model slots (the whole-law short form `contact_model:` of a third-party law
# no longer runs: the whole-law engine is retired)
materials:
  grain: {density: 2500.0, friction: 0.4, kn: 1.0e6, kt: 8.0e5, cohesion: 2.0, range: 1.0e-4}
particles:
  - {x: -0.01006, y: 0.0, radius: 0.01, material: grain, vx: 0.25, fix: [spin]}
  - {x: 0.01006, y: 0.0, radius: 0.01, material: grain, vx: -0.25, fix: [spin]}
contact:
  normal: {kind: linear_cohesion}
  tangential: {kind: linear_history}
integration: {dt: auto, safety: 0.02, duration: 1.5e-3}
diagnostics:
  - {kind: energy, every_steps: 10}
checks:
  - label: elastic law, restitution 1 (velocities outside the cohesion range)
    measured: final.particle.1.vx
    expected: "0.25"
    rtol: 1.0e-3
