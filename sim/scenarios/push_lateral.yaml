# A lateral push on the chest while standing: 40 N to the robot's left (world +y) for 0.1 s
# (impulse 4 N s) at 2 s, applied 0.1 m above the chest link's origin. The PD posture hold does
# not recover from pushes (that is the controller's job); this scenario exercises pushes, the
# F/T sensors and the fall detector. Sensor noise at its defaults, a fixed seed.
#   icub-sil sim sim/scenarios/push_lateral.yaml --csv push.csv
description: "Lateral push on the chest, 4 N s at 2 s"
duration_s: 5.0
initial:
  standing: true
posture_hold:
  kp_Nmprad: 100.0
  kd_Nmsprad: 2.0
pushes:
  - link: chest
    point_m: [0.0, 0.0, 0.1]
    direction: [0.0, 1.0, 0.0]
    impulse_Ns: 4.0
    start_s: 2.0
    duration_s: 0.1
sensors:
  seed: 42
