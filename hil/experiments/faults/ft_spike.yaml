# 700 N on the stance (left) foot F/T's z for 5 frames, 0.2 s after the push (the bound: 600 N per
# frame interval): each frame dropped in its cycle, the F/T invalid for those 5 ticks, degraded.
name: ft_spike
description: a 700 N spike on the left foot F/T for 5 frames during the step
fault: ft_spike
where: {sensor: l_foot_ft}
when: {from: push, start_s: 0.2}
parameters: {force_N: [0.0, 0.0, 700.0], torque_Nm: [0.0, 0.0, 0.0], frames: 5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.001, outcome: standing}
