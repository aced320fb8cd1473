# 10% of all frames lost at random, every bus, both ways, whole run: ridden through on the last
# good values (a source goes invalid after 12 ms without a frame: 0.1^12, never).
# Judged 30 s after the push's end: still standing.
name: loss_10pct
description: 10% random frame loss on every bus, host and boards, whole run
fault: frame_loss
where: {bus: all, direction: both}
when: {from: run, start_s: 0.0}
parameters: {probability: 0.1, seed: 2}
expect: {reaction: ride_through, recovers: true, outcome: standing, judge_after_s: 30}
