# One controller tick 2 cycles late, 0.1 s after the push (during the step): the runner sees it at
# the tick's end; the boards hold their last setpoints meanwhile (watchdog 20 ms): ridden through
# under a lenient overrun policy (docs/FAULTS.md; the policy is the runner's).
name: controller_overrun
description: one controller overrun of 2 cycles during the step
fault: controller_overrun
when: {from: push, start_s: 0.1}
parameters: {overrun_cycles: 2}
expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.001, outcome: standing}
