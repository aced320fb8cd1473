# The right (swing) foot's strain board goes silent at the trigger, with 10% random frame loss for
# the whole run: degraded (LIP placement, kinematic touchdown), the step lands, the robot stands.
name: ft_loss_trigger_loss10
description: the right foot F/T lost at the trigger, with 10% frame loss
fault: ft_loss
where: {sensor: r_foot_ft}
when: {from: trigger, start_s: 0.0}
also:
  - fault: frame_loss
    where: {bus: all, direction: both}
    when: {from: run, start_s: 0.0}
    parameters: {probability: 0.1, seed: 4}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
