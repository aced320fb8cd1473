# The r_knee board (the swinging leg) dies 0.1 s after the trigger: silent after 12 ms, the safe
# stop with the foot in the air and the ICP already beyond the stance foot: no step can land, the
# robot is not capturable.
name: silent_leg_swing
description: the r_knee joint board goes silent in the middle of the step
fault: silent_joint_board
where: {joint: r_knee}
when: {from: trigger, start_s: 0.1}
expect: {reaction: safe_stop, recovers: false, detection_bound_s: 0.012, outcome: not_capturable}
