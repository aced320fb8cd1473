# The torso_pitch board reports OverCurrent on two feet at 0.3 s: its motor off, the torso
# unpowered: the safe stop, and a fall only the crane prevents.
name: overcurrent_torso_two_feet
description: the torso_pitch joint board raises OverCurrent on two feet
fault: overcurrent
where: {joint: torso_pitch}
when: {from: run, start_s: 0.3}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: crane}
