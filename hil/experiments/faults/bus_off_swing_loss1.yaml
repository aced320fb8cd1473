# The host bus-off on right_knee_ankle (the swinging leg's knee and ankle) 0.25 s after the
# trigger, with 1% random frame loss for the whole run: the bus seen off at the next read, the
# safe stop; the leg's boards get no setpoints and hold on their watchdog: crane.
name: bus_off_swing_loss1
description: the host bus-off on right_knee_ankle in the middle of the step, with 1% frame loss
fault: bus_off
where: {bus: right_knee_ankle, node: host}
when: {from: trigger, start_s: 0.25}
also:
  - fault: frame_loss
    where: {bus: all, direction: both}
    when: {from: run, start_s: 0.0}
    parameters: {probability: 0.01, seed: 1}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.001, outcome: crane}
