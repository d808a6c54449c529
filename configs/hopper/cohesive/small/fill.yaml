# Small version of ../fill.yaml for tests and demos (as ../../small/fill.yaml): the same
# vessel with disks three times larger (r = 12-18 mm, about 1,000 of them), stiffnesses / 10
# (k2 = ks = 1e7 N/m, k1 = 5e6, kc = 0) and dt = 3e-6 s; porosity 0.24, lid removed at
# 0.02 s, no attraction (f0 = 0) as in ../fill.yaml.
# Mean particle mass m = 1.063e-2 kg, m g = 0.1043 N: a discharge's f0 = Bo x 0.1043 N.
#   granflow run configs/hopper/cohesive/small/fill.yaml
extends: ../fill.yaml
title: "small cohesive hopper: fill and settle (Luding law, f0 = 0)"
materials:
  powder: {k1: 5.0e6, k2: 1.0e7, kc: 0.0, ks: 1.0e7}
  wall: {k1: 5.0e6, k2: 1.0e7, kc: 0.0, ks: 1.0e7}
generate: {radius: {kind: uniform, lo: 0.012, hi: 0.018}, porosity: 0.24}
integration: {dt: 3.0e-6, duration: 0.5}
output: {path: ../../../../runs/hopper/cohesive/small/fill.h5}
