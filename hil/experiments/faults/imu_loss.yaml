# The IMU board goes silent on one foot, 0.5 s before the push: stale after 12 ms, ridden through
# 20 ticks, then lost: the base from the feet's kinematics, the lifted foot put down, the push
# taken on two feet.
name: imu_loss
description: the IMU lost on one foot
fault: imu_loss
where: {sensor: imu}
when: {from: push, start_s: -0.5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
