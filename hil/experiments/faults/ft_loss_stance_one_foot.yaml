# The left (stance) foot's strain board goes silent on one foot, 0.5 s before the push, and stays
# so: stale after 12 ms; degraded (contacts and CoPs held, LIP placement), never a stop; the push
# recovered by the step.
name: ft_loss_stance_one_foot
description: the left (stance) foot F/T lost on one foot
fault: ft_loss
where: {sensor: l_foot_ft}
when: {from: push, start_s: -0.5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
