# The host's CAN controller on left_hip goes bus-off on one foot, 0.5 s before the push: seen at
# the next read (1 period), its joints invalid, the safe stop 21 ticks later; the host cannot
# reach that bus, its boards hold position on their 20 ms watchdog.
# Outcome standing: the stance leg's hip boards are out of the host's reach and hold on their
# watchdog (the assumption about the boards' firmware, docs/FAULTS.md), the others on the
# host's stop.
name: bus_off
description: the host bus-off on left_hip on one foot
fault: bus_off
where: {bus: left_hip, node: host}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.001, outcome: standing}
