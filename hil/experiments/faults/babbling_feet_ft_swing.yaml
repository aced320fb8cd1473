# A babbling node (0x000 flood) on feet_ft 0.1 s into the swing: both foot F/T sensors silent
# after 12 ms. Degrade: the LIP placement re-predicted, the touchdown from kinematics; the push
# recovered.
name: babbling_feet_ft_swing
description: a babbling node on the feet's F/T bus mid-swing (both F/T sensors lost)
fault: babbling_node
where: {bus: feet_ft}
when: {from: trigger, start_s: 0.1}
parameters: {id: 0x000, frames_per_cycle: 16}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
