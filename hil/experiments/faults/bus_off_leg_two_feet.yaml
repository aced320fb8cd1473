# The host bus-off on left_knee_ankle on two feet at 0.3 s: seen at the next read, the safe stop;
# the left knee and ankle boards get no setpoints and hold on their watchdog, the others on
# the host's stop: standing.
name: bus_off_leg_two_feet
description: the host bus-off on left_knee_ankle on two feet
fault: bus_off
where: {bus: left_knee_ankle, node: host}
when: {from: run, start_s: 0.3}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.001, outcome: standing}
