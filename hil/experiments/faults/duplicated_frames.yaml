# 5% of the frames arrive twice, every bus, both ways, from the push on: the same value twice.
name: duplicated_frames
description: 5% duplicated frames on every bus, from the push on
fault: duplicated_frames
where: {bus: all, direction: both}
when: {from: push, start_s: 0.0}
parameters: {probability: 0.05, seed: 3}
expect: {reaction: ride_through, recovers: true, outcome: standing}
