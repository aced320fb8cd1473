# The IMU lost at the touchdown: stale after 12 ms. By design the controller keeps balancing on
# two feet on the leg kinematics (degrade) and stands.
name: imu_loss_touchdown
description: the IMU lost at the touchdown
fault: imu_loss
where: {sensor: imu}
when: {from: touchdown, start_s: 0.0}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
