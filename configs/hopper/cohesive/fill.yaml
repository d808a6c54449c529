# Fill and settle the cohesive full-size hopper (as ../fill.yaml, thesis 0load.DAT): about 9,000
# disks (radii 4-6 mm) placed at 1/1.5 of their size around the insert, expanded to porosity
# 0.24, the lid removed at 0.02 s, then cycled until the mean unbalanced-force ratio is below
# 1e-2 (after at least 0.05 s) or 0.5 s have passed.
# The fill has the Luding law without the attraction (f0 = 0): cohesion is switched on at the
# discharge (its f0), so that every Bond number starts from the same loaded state (one fill per
# seed serves a whole sweep). Why: a fill with f0 in the closed vessel hangs from the lid (small
# hopper, Bo = 20: the lid held 16 N of the bed's 107 N when the criterion stopped it at
# 0.094 s), and the plastic expansion overlaps keep the bed jammed against the lid even with
# f0 = 0 at porosity 0.22 (18 N); at 0.24, with the lid taken away once the expansion is over,
# the walls carry the bed's weight (small hopper: lid 0, settled at 0.26 s).
#   granflow run configs/hopper/cohesive/fill.yaml
extends: _base.yaml
title: "cohesive hopper: fill and settle (Luding law, f0 = 0)"
contact_model: {f0: 0.0}
events:
  - {at: 0.02, remove: [lid]}
generate:
  region: vessel
  exclude: [insert, baffle]
  radius: {kind: uniform, lo: 0.004, hi: 0.006}
  porosity: 0.24
  seed: 1
  material: powder
integration: {dt: 2.5e-7, duration: 0.5}
diagnostics:
  - {kind: unbalanced, mode: mean, stop_below: 1.0e-2, min_time: 0.05, every: 1.0e-3}
  - {kind: wall_forces, walls: [vessel, insert, lid, bottom], every: 1.0e-3}
  - {kind: pictures, every: 0.05, colour_by: layer, layers: 10}
output: {path: ../../../runs/hopper/cohesive/fill.h5}
