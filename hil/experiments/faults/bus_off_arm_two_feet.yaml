# The host bus-off on left_arm on two feet at 0.3 s: seen at the next read; the arm's boards get
# no setpoints and damp. An arm is not needed to stand: by design the controller degrades (holds
# that arm), recovers the push and stands.
name: bus_off_arm_two_feet
description: the host bus-off on left_arm on two feet
fault: bus_off
where: {bus: left_arm, node: host}
when: {from: run, start_s: 0.3}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.001, outcome: standing}
