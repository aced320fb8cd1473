# The r_hip_yaw board resets (idle, no broadcast policy) on one foot, 0.5 s before the push:
# silent after 12 ms, the safe stop 21 ticks later. The reset board's joint is unpowered: crane
# (measured: not fallen, the free hip yaw keeps the robot moving at about 10 mm/s).
name: board_reset
description: the r_hip_yaw joint board resets on one foot
fault: board_reset
where: {joint: r_hip_yaw}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: crane}
