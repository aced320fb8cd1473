# The l_elbow board dies at the trigger: silent after 12 ms. By design the controller holds that
# arm (degrade), lands the step and stands.
name: silent_arm_trigger
description: the l_elbow joint board goes silent at the trigger
fault: silent_joint_board
where: {joint: l_elbow}
when: {from: trigger, start_s: 0.0}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
