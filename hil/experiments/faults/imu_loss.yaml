# The IMU board goes silent on one foot, 0.5 s before the push: stale after 12 ms, ridden through
# 20 ticks, then the safe stop.
name: imu_loss
description: the IMU lost on one foot
fault: imu_loss
where: {sensor: imu}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012}
