# Every bus's frames reach the host 12 cycles late from 0.5 s before the push on (on one foot, as
# the silent-board rows): the onset is a gap of 13 frame intervals, beyond the 11.5 ms silence
# allowance, so the host latches the boards silent (later frames do not clear it) and the
# controller stops safely as for a silent board, N + 1 ticks after the detection.
name: late_frames_12ms
description: frames to the host 12 cycles late on every bus, 0.5 s before the push
fault: late_frames
where: {bus: all, direction: to_host}
when: {from: push, start_s: -0.5}
parameters: {delay_cycles: 12}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: standing}
