# The r_elbow board reports OverCurrent (hwFault, motor off) on one foot, 0.5 s before the push:
# the sporadic STATUS within 10 ms + 2 periods = 12 ms. An arm is not needed to stand: by design
# the controller degrades (holds that arm) and keeps balancing, recovers the push and stands.
name: overcurrent
description: the r_elbow joint board raises OverCurrent on one foot
fault: overcurrent
where: {joint: r_elbow}
when: {from: push, start_s: -0.5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
