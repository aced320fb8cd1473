# The r_hip_yaw board is power-cycled on one foot, 0.5 s before the push: idle, no broadcast
# policy, so silent (12 ms); no restart at run time: the safe stop.
# Outcome standing: on one foot before the push the ICP is inside the stance foot at the stop, the
# position hold keeps the robot on it.
name: board_reset
description: the r_hip_yaw joint board resets on one foot
fault: board_reset
where: {joint: r_hip_yaw}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: standing}
