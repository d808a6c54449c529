# Small version of ../fill.yaml for tests and demos (well under a minute): the same vessel and
# method with disks three times larger (r = 12-18 mm, 1,030 of them), k_n = k_s = 1e7 N/m
# and dt = 3e-6 s (still ~24 steps per contact). Porosity 0.22 instead of 0.20: at 0.20 these
# 1,057 large disks jam after the expansion (the lid carries 20 kN, 190 times their weight, and
# the unbalanced-force ratio is below 1e-2 at once, a false "settled"); at 0.22 they settle under
# gravity as the full-size hopper does at 0.20 (lid force 0, the walls carry the weight).
#   granflow run configs/hopper/small/fill.yaml
extends: ../fill.yaml
title: "small hopper: fill and settle"
materials:
  powder: {kn: 1.0e7, ks: 1.0e7}
  wall: {kn: 1.0e7, ks: 1.0e7}
generate: {radius: {kind: uniform, lo: 0.012, hi: 0.018}, porosity: 0.22}
integration: {dt: 3.0e-6, duration: 0.5}
output: {path: ../../../runs/hopper/small/fill.h5}
