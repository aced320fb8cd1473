# The host bus-off on feet_ft on one foot, 0.5 s before the push: both foot F/T sensors share that
# bus, so both are lost at the next read. Degrade: the contact states and CoPs held, the LIP
# placement, the kinematic touchdown; the push recovered.
name: bus_off_feet_ft
description: the host bus-off on the feet's F/T bus on one foot (both F/T sensors lost)
fault: bus_off
where: {bus: feet_ft, node: host}
when: {from: push, start_s: -0.5}
expect: {reaction: degrade, recovers: true, detection_bound_s: 0.001, outcome: standing}
