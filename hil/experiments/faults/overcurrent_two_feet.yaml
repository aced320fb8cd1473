# The r_elbow board reports OverCurrent (hwFault, motor off) on two feet at 0.3 s, before the
# move onto one foot: seen within 12 ms (the sporadic STATUS). An arm is not needed to stand: by
# design the controller degrades (holds that arm), moves onto the left foot, recovers the push and
# stands; judged 30 s after the push's end.
name: overcurrent_two_feet
description: the r_elbow joint board raises OverCurrent on two feet
fault: overcurrent
where: {joint: r_elbow}
when: {from: run, start_s: 0.3}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing,
         judge_after_s: 30}
