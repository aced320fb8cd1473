# The r_shoulder_pitch board resets mid-swing, 0.25 s after the trigger: idle, silent after
# 12 ms. By design the controller holds that arm (degrade), lands the step and stands.
name: board_reset_arm_swing
description: the r_shoulder_pitch joint board resets in the middle of the step
fault: board_reset
where: {joint: r_shoulder_pitch}
when: {from: trigger, start_s: 0.25}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
