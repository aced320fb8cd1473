# The r_knee board dies (neither sends nor drives) on one foot, 0.5 s before the push: silent
# after (10 + 1) periods + one feedback interval = 12 ms, the safe stop 21 ticks later. The
# swing leg's knee is then unpowered: crane. Measured: the hold keeps the robot on the stance
# foot 30 s later, the free leg still moving it (about 6 mm/s).
name: silent_joint_board
description: the r_knee joint board goes silent on one foot
fault: silent_joint_board
where: {joint: r_knee}
when: {from: push, start_s: -0.5}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: crane,
         judge_after_s: 30}
