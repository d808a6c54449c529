# The control: the same fill discharged without cohesion (Bo = 0: f0 = 0, kc = 0; the Luding
# law's plastic loading stays).
extends: discharge.yaml
title: "small cohesive hopper: discharge without cohesion (Bo = 0)"
contact_model: {f0: 0.0}
output: {path: ../../../../runs/hopper/cohesive/small/discharge_no_cohesion.h5}
