# The right (swing) foot's strain board goes silent at the push and stays so: stale after 12 ms,
# degraded (LIP placement, kinematic touchdown); tests/control/ft_degradation_test.cpp recovers
# the same push in process.
name: ft_loss
description: the right foot F/T lost from the push on
fault: ft_loss
where: {sensor: r_foot_ft}
when: {from: push, start_s: 0.0}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.012, outcome: standing}
