# The l_hip_roll (stance) encoder reads 0.1 rad off for 5 cycles, 0.1 s after the push (100 rad/s
# in one frame, beyond the 20 rad/s bound): dropped in each frame's cycle, ridden through.
name: encoder_jump
description: a 0.1 rad encoder glitch on l_hip_roll for 5 cycles during the step
fault: encoder_jump
where: {joint: l_hip_roll}
when: {from: push, start_s: 0.1, duration_cycles: 5}
parameters: {offset_rad: 0.1}
expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.001, outcome: standing}
