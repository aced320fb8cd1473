# A pushes list: one push of each timing, a frame of interest, the event numbers' ends.
experiment:
  pushes:
    - {after_one_foot_s: 1.35, j0_fraction: 1.8}
    - {at_s: 0.25, impulse_Ns: 2, direction: [1, 0], link: imu_frame, point_m: [0.01, 0.02, 0.03]}
    - {after_trigger_s: 0.2, trigger: 100, impulse_Ns: 1, duration_s: 0.05}
    - {after_touchdown_s: 3599, touchdown: 1, impulse_Ns: 3}
  max_duration_s: 3600
