# The IMU board goes silent on one foot, 0.5 s before the push: stale after 12 ms. By design the
# controller degrades (balances on the leg kinematics, finishes a step under way, takes no new one)
# and keeps standing; the push that follows (1.8 J0) then needs a step it may not take: beyond
# J0, not capturable.
name: imu_loss
description: the IMU lost on one foot
fault: imu_loss
where: {sensor: imu}
when: {from: push, start_s: -0.5}
expect: {reaction: degrade, recovers: false, detection_bound_s: 0.012, outcome: not_capturable}
