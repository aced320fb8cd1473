# Every frame lost for 5 cycles every 100 cycles, every bus, both ways, from the push on: 5 ms is
# inside the 10-period silence allowance and the boards' 20 ms watchdog.
name: loss_burst5
description: bursts of 5 lost cycles every 100 cycles on every bus, from the push on
fault: loss_burst
where: {bus: all, direction: both}
when: {from: push, start_s: 0.0}
parameters: {burst_cycles: 5, burst_period_cycles: 100}
expect: {reaction: ride_through, recovers: true, outcome: standing}
