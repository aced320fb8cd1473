name: edge
fault: frame_loss
where: {bus: all, direction: to_boards, id_mask: 2047, id_match: 2047}
when: {from: run, start_s: 0, duration_cycles: 1000000000}
parameters: {probability: 1, seed: 18446744073709551615}
also:
  - {fault: bus_off, where: {bus: left_hip, node: host}, when: {from: touchdown, start_s: -1e308}}
  - {fault: encoder_jump, where: {joint: l_knee}, parameters: {offset_rad: -1e308}, detection_bound_s: 1e-300}
expect: {reaction: safe_stop, recovers: false, outcome: not_capturable, judge_after_s: 1e308}
