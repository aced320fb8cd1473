# The r_knee (landing) encoder reads 0.1 rad off for 5 cycles at the touchdown (100 rad/s in one
# frame, beyond the 20 rad/s bound): dropped in each frame's cycle, ridden through.
name: encoder_jump_touchdown
description: a 0.1 rad encoder glitch on r_knee for 5 cycles at the touchdown
fault: encoder_jump
where: {joint: r_knee}
when: {from: touchdown, start_s: 0.0, duration_cycles: 5}
parameters: {offset_rad: 0.1}
expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.001, outcome: standing}
