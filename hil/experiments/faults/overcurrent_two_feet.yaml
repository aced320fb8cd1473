# The r_elbow board raises OverCurrent (hwFault, motor off) on two feet at 0.3 s: seen within
# 12 ms, the arm joint lost 21 ticks later. The controller holds that arm and stands on two
# feet; it refuses the experiment's one-foot request from then on, so no push comes: judged
# standing 30 s later.
name: overcurrent_two_feet
description: the r_elbow joint board raises OverCurrent on two feet
fault: overcurrent
where: {joint: r_elbow}
when: {from: run, start_s: 0.3}
expect: {reaction: degrade, recovers: false, detection_bound_s: 0.012, outcome: standing,
         judge_after_s: 30}
