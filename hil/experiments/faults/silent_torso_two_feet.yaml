# The torso_pitch board dies on two feet at 0.3 s: silent after 12 ms, the safe stop 21 ticks
# later. The torso is then unpowered and the upper body tips over: crane.
name: silent_torso_two_feet
description: the torso_pitch joint board goes silent on two feet
fault: silent_joint_board
where: {joint: torso_pitch}
when: {from: run, start_s: 0.3}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: crane}
