# A node floods right_knee_ankle with identifier 0x000 (16 frames per cycle: the bus is full) on
# one foot, 0.5 s before the push: that bus's boards are silent (12 ms) and get no setpoints
# (their watchdog holds position after 20 ms); the host stops safely.
# Outcome standing: that leg bus's boards are out of the host's reach and hold on their
# watchdog (the assumption about the boards' firmware, docs/FAULTS.md), the others on the
# host's stop.
name: babbling_node
description: a babbling high-priority node on right_knee_ankle on one foot
fault: babbling_node
where: {bus: right_knee_ankle}
when: {from: push, start_s: -0.5}
parameters: {id: 0x000, frames_per_cycle: 16}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: standing}
