# Drop from 5 cm: the home posture, feet level, released with its lowest sole corner 5 cm above
# the ground, then held by the PD posture hold. The gravity compensation is frozen at its initial
# value (a constant torque, hence conservative): the live compensation is computed for feet on
# the ground and does work on the joints in flight, so the energy balance would not hold with it.
# Without the live compensation the PD has to hold the robot's sway against gravity by itself:
# kp 300 N m/rad keeps the sway stable (at kp 100 the robot tips over), kd 5 N m s/rad damps it.
# tests/sim/drop_test.cpp checks penetration and energy.
#   icub-sil sim sim/scenarios/drop_5cm.yaml --csv drop.csv
description: "Drop from 5 cm, PD hold with frozen gravity compensation"
duration_s: 3.0
initial:
  standing: true
  drop_height_m: 0.05
posture_hold:
  kp_Nmprad: 300.0
  kd_Nmsprad: 5.0
  gravity_compensation: frozen
