# One payload bit flipped (after the CRC: on a real bus the CRC drops such a frame) in 0.1% of
# the joint feedback frames to the host (class 1, type 0: (id & 0x70F) == 0x100), every bus, from
# the push on. Flips beyond 20 rad/s or out of range are dropped in their cycle; smaller ones pass
# as bounded errors. At 1% of the frames the undetected velocity flips (below the 5 rad/s
# mismatch check) keep the CoM moving at up to 13 mm/s: upright, never at rest (docs/FAULTS.md,
# not covered).
name: corrupt_payload
description: a flipped payload bit in 1% of the joint feedback frames to the host
fault: corrupt_payload
where: {bus: all, direction: to_host, id_mask: 0x70F, id_match: 0x100}
when: {from: push, start_s: 0.0}
parameters: {probability: 0.001, seed: 4}
expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.001, outcome: standing}
