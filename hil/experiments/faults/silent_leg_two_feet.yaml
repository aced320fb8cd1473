# The l_knee board dies on two feet at 0.3 s: silent after 12 ms, the safe stop 21 ticks later.
# The knee is unpowered, but the two legs' closed chain in the boards' position hold carries it:
# standing, judged 30 s after the stop (measured: at rest from 14 s on).
name: silent_leg_two_feet
description: the l_knee joint board goes silent on two feet
fault: silent_joint_board
where: {joint: l_knee}
when: {from: run, start_s: 0.3}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: standing,
         judge_after_s: 30}
