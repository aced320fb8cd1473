# The paper's push experiment (Dafarra, Romano, Nori, Humanoids 2016, section IV): the robot
# stands on two feet, moves onto its left foot (CoM over the foot, right foot unloaded, lifted
# 5 cm), and 1.35 s later takes a lateral push on the chest toward its right, the swing foot's
# side, strong enough to bring the ICP out of the foot. The trigger fires, the right foot steps
# to the capture point predicted for touchdown, and the robot comes to rest on two feet.
# These values are also the built-in defaults of `icub-sil push-recovery`.
#
# The push: 1.8 J0 (J0 = m w0 r_max = 2.76 N s, the most balancing alone can take with the CoP's
# 2 cm reach; it falls from about 1.1 J0), 4.97 N s over 0.1 s. The one-step bound J1 is 6.9 N s
# at T = 0.55 s (docs/design.md, targets).
#   icub-sil push-recovery hil/experiments/scenarios/paper_push_recovery.yaml --csv run.csv --plot run.png
#   icub-sil push-recovery hil/experiments/scenarios/paper_push_recovery.yaml --model lip
#   icub-sil push-recovery hil/experiments/scenarios/paper_push_recovery.yaml --no-step     # falls
description: "The paper's push experiment: one foot, lateral push toward the swing foot, a step"
experiment:
  one_foot_at_s: 0.5
  rate_hz: 1000
  push:
    after_one_foot_s: 1.35
    j0_fraction: 1.8
    duration_s: 0.1
    direction: [0.0, -1.0]
    link: chest
    point_m: [0.0, 0.0, 0.0]
  stepping: true
  placement_model: flip
  step_time_s: 0.55
  settle_s: 3.0                 # standing judged 3 s after the last touchdown (at least 3)
  max_duration_s: 30.0
sensors:
  seed: 1
