# 700 N on the landing (right) foot F/T's z for 3 frames at the touchdown, with 1% random frame
# loss for the whole run: each frame dropped in its cycle (600 N per frame interval), degraded for
# those frames, the robot stands.
name: ft_spike_touchdown_loss1
description: a 700 N spike on the right foot F/T at the touchdown, with 1% frame loss
fault: ft_spike
where: {sensor: r_foot_ft}
when: {from: touchdown, start_s: 0.0}
parameters: {force_N: [0.0, 0.0, 700.0], torque_Nm: [0.0, 0.0, 0.0], frames: 3}
also:
  - fault: frame_loss
    where: {bus: all, direction: both}
    when: {from: run, start_s: 0.0}
    parameters: {probability: 0.01, seed: 5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.001, outcome: standing}
