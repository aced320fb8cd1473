# The r_knee board resets at the touchdown, with 10% frame loss: silent after 12 ms, the safe
# stop 21 ticks later with the landed leg's knee unpowered: crane.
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
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: crane}
