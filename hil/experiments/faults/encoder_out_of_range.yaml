# The l_ankle_roll encoder reads 0.5 rad past its upper limit (0.4 beyond the 0.1 rad margin) from
# 0.5 s before the push on: invalid in the frame's cycle, the safe stop 21 ticks later.
# Outcome standing: the stop comes on one foot before the push, the ICP inside the stance foot.
name: encoder_out_of_range
description: the l_ankle_roll encoder reads beyond its range on one foot
fault: encoder_out_of_range
where: {joint: l_ankle_roll}
when: {from: push, start_s: -0.5}
parameters: {beyond_limit_rad: 0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.001, outcome: standing}
