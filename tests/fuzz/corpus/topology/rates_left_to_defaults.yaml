# The default CAN topology: the iCub's 23 torque-controlled joints, the two foot F/T sensors and
# the IMU, all at the 1 kHz control rate, on nine 1 Mbit/s buses (docs/results.md, CAN buses, says why).
# Check it with `icub-controller bus-load firmware_if/topologies/icub_1khz.yaml`.
#
# One 1 ms cycle holds at most 7 full frames (135 bits each, firmware_if/PROTOCOL.md); a bus is
# refused above 80% worst-case load. Each joint board owns one joint and reads one word of the
# host's setpoint frame, so a bus holds at most four joints (addresses 1-4): a 1 kHz setpoint
# plus four 1 kHz feedback frames is already 67.5% of a bus. Legs are split hip / knee-ankle
# (three joints: 54%); a foot F/T (force + torque, 7 bytes each at 1 kHz: 25%) fits on neither
# leg bus under 80% once STATUS is budgeted, so both feet share one bus; the IMU has its own.
control_rate_hz: 500
detection:
  silent_after_periods: 10   # no joint feedback for 10 ms: the board is silent (rides through 5-cycle loss bursts)
  stale_after_periods: 10    # no F/T or IMU frame for 10 ms: the sensor is stale
joint_defaults:
  status_hz: 10               # periodic STATUS, decimated ...
  status_sporadic_max_hz: 100 # ... plus STATUS at once on a fault or mode change, at most every 10 ms
  watchdog_s: 0.02            # a board with no setpoint for 20 ms goes to its safe state
buses:
  - name: torso
    interface: can0
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: torso_pitch}
      - {address: 2, joint: torso_roll}
      - {address: 3, joint: torso_yaw}
  - name: left_arm
    interface: can1
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: l_shoulder_pitch}
      - {address: 2, joint: l_shoulder_roll}
      - {address: 3, joint: l_shoulder_yaw}
      - {address: 4, joint: l_elbow}
  - name: right_arm
    interface: can2
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: r_shoulder_pitch}
      - {address: 2, joint: r_shoulder_roll}
      - {address: 3, joint: r_shoulder_yaw}
      - {address: 4, joint: r_elbow}
  - name: left_hip
    interface: can3
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: l_hip_pitch}
      - {address: 2, joint: l_hip_roll}
      - {address: 3, joint: l_hip_yaw}
  - name: left_knee_ankle
    interface: can4
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: l_knee}
      - {address: 2, joint: l_ankle_pitch}
      - {address: 3, joint: l_ankle_roll}
  - name: right_hip
    interface: can5
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: r_hip_pitch}
      - {address: 2, joint: r_hip_roll}
      - {address: 3, joint: r_hip_yaw}
  - name: right_knee_ankle
    interface: can6
    bitrate_bps: 1000000
    boards:
      - {address: 1, joint: r_knee}
      - {address: 2, joint: r_ankle_pitch}
      - {address: 3, joint: r_ankle_roll}
  # Torque full scale 60 N m: the simulated heel strike at the paper's touchdown reaches 49 N m
  # about the foot's y axis (a saturated frame makes the F/T unusable: the controller degrades).
  # iCub's FTSens is typically calibrated to 35 N m (Tx, Ty): on the robot, configure the
  # sensor's own calibrated range here.
  - name: feet_ft
    interface: can7
    bitrate_bps: 1000000
    boards:
      - {address: 13, strain: l_foot_ft, force_full_scale_N: 1000, torque_full_scale_Nm: 60}
      - {address: 12, strain: r_foot_ft, force_full_scale_N: 1000, torque_full_scale_Nm: 60}
  - name: imu
    interface: can8
    bitrate_bps: 1000000
    boards:
      - {address: 14, inertial: imu}
