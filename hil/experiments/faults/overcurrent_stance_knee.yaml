# The l_knee (stance) board reports OverCurrent on one foot, 0.5 s before the push: hwFault, its
# motor off, the stance knee unpowered: the safe stop, and a fall only the crane prevents.
name: overcurrent_stance_knee
description: the l_knee (stance) joint board raises OverCurrent on one foot
fault: overcurrent
where: {joint: l_knee}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: crane}
