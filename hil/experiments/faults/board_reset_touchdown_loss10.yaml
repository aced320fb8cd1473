# The r_knee board (the landing leg) resets at the touchdown, with 10% random frame loss for the
# whole run: silent after 12 ms, the safe stop on two feet with the ICP well inside them (8 cm at
# the touchdown): the position hold keeps the robot standing.
name: board_reset_touchdown_loss10
description: the r_knee joint board resets at the touchdown, with 10% frame loss
fault: board_reset
where: {joint: r_knee}
when: {from: touchdown, start_s: 0.0}
also:
  - fault: frame_loss
    where: {bus: all, direction: both}
    when: {from: run, start_s: 0.0}
    parameters: {probability: 0.1, seed: 3}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: standing}
