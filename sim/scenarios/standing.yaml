# Standing still on both feet in the home posture, held by the simulator's gravity-compensated PD
# posture hold (sim/posture_hold.hpp). The robot starts at the static equilibrium of the contact
# model (initial.settled, see sim/scenario.hpp), so there is no settling transient to wait for.
# tests/sim/standing_test.cpp checks it: from 1 s to 10 s the contact forces sum to m g within
# 0.5 %, no corner slips and the CoM drifts less than 1 mm.
#   icub-sil sim sim/scenarios/standing.yaml --csv standing.csv
description: "Standing in the home posture, gravity-compensated PD hold, no pushes"
duration_s: 10.0
sim:
  period_s: 0.001
  substeps: 4
initial:
  standing: true
  settled: true
posture_hold:
  kp_Nmprad: 100.0
  kd_Nmsprad: 2.0
  gravity_compensation: live
