# The l_knee (stance) encoder reads 0.5 rad past its upper limit on one foot, 0.5 s before the
# push: invalid in the frame's cycle, the safe stop 21 ticks later, on one foot with the ICP inside
# it: the position hold keeps the robot standing.
name: encoder_out_of_range_stance_knee
description: the l_knee (stance) encoder reads beyond its range on one foot
fault: encoder_out_of_range
where: {joint: l_knee}
when: {from: push, start_s: -0.5}
parameters: {beyond_limit_rad: 0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.001, outcome: standing}
