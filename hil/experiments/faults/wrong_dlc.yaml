# 1% of the frames to the host with another DLC, every bus, from the push on: the decoder rejects
# them (kWrongDlc, counted), so they are lost frames.
name: wrong_dlc
description: 1% of the frames to the host with a wrong DLC, every bus, from the push on
fault: wrong_dlc
where: {bus: all, direction: to_host}
when: {from: push, start_s: 0.0}
parameters: {probability: 0.01, seed: 5}
expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.001, outcome: standing}
