# The IMU lost at the push, with 10% random frame loss over the whole run: stale after 12 ms,
# lost 20 ticks later, by when the push has started the step (or, on one foot, the lost IMU puts
# the foot down at the capture point's placement): the step finishes on the feet's kinematics,
# the push recovered, standing.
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
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
