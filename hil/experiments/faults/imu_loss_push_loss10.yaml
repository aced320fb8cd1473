# The IMU lost at the push's start, with 10% random frame loss on every bus for the whole run. By
# design the controller keeps balancing on the leg kinematics and takes no new step: the step the
# push needs (1.8 J0 > J0) is never taken, the push is not capturable.
name: imu_loss_push_loss10
description: the IMU lost at the push, with 10% random frame loss
fault: imu_loss
where: {sensor: imu}
when: {from: push, start_s: 0.0}
also:
  - fault: frame_loss
    where: {bus: all, direction: both}
    when: {from: run, start_s: 0.0}
    parameters: {probability: 0.1, seed: 2}
expect: {reaction: degrade, recovers: false, detection_bound_s: 0.012, outcome: not_capturable}
