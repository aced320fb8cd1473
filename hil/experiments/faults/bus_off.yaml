# The host's CAN controller on left_hip goes bus-off on one foot, 0.5 s before the push: seen at
# the next read (1 period), its joints invalid, the safe stop 21 ticks later; the host cannot
# reach that bus, its boards damp after their 20 ms watchdog.
# Outcome crane: the stance leg's hip is unpowered once its boards damp.
name: bus_off
description: the host bus-off on left_hip on one foot
fault: bus_off
where: {bus: left_hip, node: host}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.001, outcome: crane}
