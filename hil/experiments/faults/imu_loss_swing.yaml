# The IMU lost 0.25 s after the trigger, in the middle of the step: stale after 12 ms. By design
# the controller finishes the step under way on the leg kinematics (degrade), lands and stands.
name: imu_loss_swing
description: the IMU lost in the middle of the step
fault: imu_loss
where: {sensor: imu}
when: {from: trigger, start_s: 0.25}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
