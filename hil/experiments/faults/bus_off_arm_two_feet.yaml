# The host bus-off on left_arm on two feet at 0.3 s: seen at the next read; the arm's boards get
# no setpoints and hold on their watchdog. The arm's joints are lost: the controller holds that
# arm and stands on two feet; it refuses the experiment's one-foot request from then on, so no
# push comes: judged standing 30 s later.
name: bus_off_arm_two_feet
description: the host bus-off on left_arm on two feet
fault: bus_off
where: {bus: left_arm, node: host}
when: {from: run, start_s: 0.3}
expect: {reaction: degrade, recovers: false, detection_bound_s: 0.001, outcome: standing,
         judge_after_s: 30}
