# The boards' frames reach the host 3 cycles late on every bus from the push on: not detectable
# per frame (protocol v1.0 has no timestamps), 3 ms of extra latency, ridden through.
name: late_frames
description: frames to the host 3 cycles late on every bus, from the push on
fault: late_frames
where: {bus: all, direction: to_host}
when: {from: push, start_s: 0.0}
parameters: {delay_cycles: 3}
expect: {reaction: ride_through, recovers: true, outcome: standing}
