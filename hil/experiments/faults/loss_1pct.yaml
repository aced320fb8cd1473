# 1% of all frames lost at random, on every bus, both ways, for the whole run (docs/FAULTS.md).
# Nothing to detect: a source goes invalid only after 12 ms without a frame (0.01^12: never).
name: loss_1pct
description: 1% random frame loss on every bus, host and boards, whole run
fault: frame_loss
where: {bus: all, direction: both}
when: {from: run, start_s: 0.0}
parameters: {probability: 0.01, seed: 1}
expect: {reaction: ride_through, recovers: true, outcome: standing}
