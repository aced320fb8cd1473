# The r_elbow board reports OverCurrent (hwFault, motor off) on one foot, 0.5 s before the push:
# the sporadic STATUS within 10 ms + 2 periods = 12 ms; 21 ticks later the arm joint is lost: the
# arm held, the lifted foot put down, the push taken on two feet; standing 30 s later.
name: overcurrent
description: the r_elbow joint board raises OverCurrent on one foot
fault: overcurrent
where: {joint: r_elbow}
when: {from: push, start_s: -0.5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing,
         judge_after_s: 30}
