# The robot configuration (hil/runtime/robot_config.hpp, docs/DEPLOYMENT.md): the defaults, as
# `icub-controller print-config` writes them. Keys left out keep these values.
controller:
  period_s: 0.001  # s, the control period (the topology's rate); a finite number in (0, 1]
  gain_ramp_s: 2  # s, the feedback gains ramp from 0 over this from activation (0: off); a finite number in [0, 600]
  estimator:
    period_s: 0.001  # s, the tick period (the controller's period_s); a finite number in (0, 1]
    joint_velocity_cutoff_hz: 20  # Hz, -3 dB frequency of the joint-velocity low-pass (below 0.5 / period_s); a finite number in (0, 100000]
    gyro_bias_window_s: 0.2  # s, standing-still averaging of the gyro bias and heading at start (>= period_s); a finite number in (0, 3600]
    orientation_time_constant_s: 0.1  # s, the complementary filter's pull of the base orientation to the IMU; a finite number in (0, 3600]
    contact_on_N: 15  # N, a foot's normal force above this turns its contact on (> contact_off_N); a finite number > 0
    contact_off_N: 5  # N, below this the contact turns off; a finite number > 0
    initial_heading_foot: left  # the sole whose heading is initial_yaw_rad at start; left or right
    initial_xy_m: [0, 0]  # m, world x, y of the midpoint of the two sole origins at start; each a finite number
    initial_yaw_rad: 0  # rad, that sole's heading at start; a finite number
    angular_velocity_from_contacts: false  # base angular velocity from the contacts (true) or the gyro (false)
    max_stale_s: 0.02  # s, sources older than this are stale; a finite number in (0, 3600]
    joint_limit_margin_rad: 0.1  # rad, joint positions beyond the model's limits by more are invalid; a finite number >= 0
    max_joint_speed_radps: 20  # rad/s, joint speeds above this are invalid; a finite number > 0
    quaternion_norm_tolerance: 0.01  # | |q| - 1 | above this: the IMU sample is invalid; a finite number in (0, 0.5)
    min_com_height_m: 0.05  # m, z0 floor for omega0; a finite number > 0
  contact:
    friction_coefficient: 0.33333333333333331  # the contacts' Coulomb friction; a finite number > 0
    torsional_coefficient: 0.013333333333333334  # m, |tau_z| <= this * f_z; a finite number > 0
    min_normal_force_N: 10  # N, a loaded foot's least normal force; a finite number >= 0
    cop_rectangle:
      x_min: -0.05  # m, heel side; a finite number < 0
      x_max: 0.1  # m, toe side; a finite number > 0
      y_min: -0.02  # m, right side (the left foot's inner side); a finite number < 0
      y_max: 0.02  # m, left side (its outer side; mirrored for the right foot); a finite number > 0
    weight_linear: 1  # 1/N^2, the momentum-rate error's linear weight; a finite number > 0
    weight_angular: 1  # 1/(N m)^2, the momentum-rate error's angular weight; a finite number > 0
    regularisation_force: 0.0001  # the regulariser on each foot's force components; a finite number > 0
    regularisation_moment: 0.001  # the regulariser on each foot's moment components; a finite number > 0
  momentum:
    com_kp_1ps2: 50  # 1/s^2 (times the mass), the CoM's stiffness; a finite number >= 0
    com_kd_1ps: 14  # 1/s (times the mass), the CoM's damping; a finite number >= 0
    com_kd_without_imu_1ps: 7  # 1/s (times the mass), the CoM's damping while the base comes from the feet; a finite number >= 0
    com_ki_1ps3: 0  # 1/s^3 (times the mass), the CoM's integral; a finite number >= 0
    angular_kd_1ps: 4  # 1/s, damping on the angular momentum; a finite number >= 0
    base_orientation_kp_Nmprad: 50  # N m/rad, stiffness on the base orientation error on one foot; a finite number >= 0
    base_orientation_kp_two_feet_Nmprad: 10  # N m/rad, the same on two feet; a finite number >= 0
    angular_ki_1ps2: 0  # 1/s^2, on the angular momentum's integral; a finite number >= 0
  postural:
    kp_1ps2: 10  # 1/s^2, the postural task's stiffness; a finite number >= 0
    kd_1ps: 6  # 1/s, its damping; a finite number >= 0
    weight_legs: 1  # the torque problem's weight of the leg joints; a finite number > 0
    weight_upper_body: 100  # the same for the torso and arms; a finite number > 0
  contact_feedback:
    kp_1ps2: 25  # 1/s^2, a sole in contact back to lying flat; a finite number >= 0
    kd_1ps: 0  # 1/s, damping of its velocity; a finite number >= 0
  swing:
    kp_1ps2: 1600  # 1/s^2, the swing sole's stiffness; a finite number >= 0
    kd_1ps: 80  # 1/s, its damping; a finite number >= 0
  knee_guard:
    enabled: true  # a swinging knee near straight: its flexion task takes the leg's length
    full_flexion_rad: 0.05  # rad, bent less than this the knee task alone takes the leg's length; a finite number >= 0
    free_flexion_rad: 0.15  # rad, bent more the sole task alone (> full_flexion_rad); the knee task's aim; a finite number in (0, 1.5)
    flexion_time_s: 0.25  # s, the knee's reference reaches free_flexion_rad over this (minimum jerk); a finite number in (0, 10]
    kp_1ps2: 1600  # 1/s^2, the knee task's stiffness; a finite number >= 0
    kd_1ps: 80  # 1/s, its damping; a finite number >= 0
  friction:
    viscous_fraction: 0  # the fraction of the legs' viscous friction fed forward; a finite number in [0, 1]
  sequence:
    shift_duration_s: 2  # s, the CoM moves over the stance foot; a finite number in (0, 3600]
    unload_duration_s: 1  # s, the swing foot's load ramps to zero; a finite number in (0, 3600]
    lift_duration_s: 1  # s, the swing foot rises; a finite number in (0, 3600]
    lift_height_m: 0.05  # m, how high; a finite number in [0, 0.3)
    com_target_x_m: 0.025  # m, the CoM's target in the stance sole frame, x (inside contact.cop_rectangle); a finite number
    com_target_y_m: 0  # m, y toward the stance foot's outer side (inside contact.cop_rectangle); a finite number
    com_lowering_m: 0.02  # m, the CoM goes down by this on the way; a finite number in [0, 0.15)
    put_down_s: 0.3  # s, a source lost on one foot: the lifted foot straight back down over this; a finite number in [0.1, 2]
  step:
    enabled: true  # step when the ICP leaves the foot (false: balance alone)
    model: flip  # the placement model: lip (eq. 7, at the trigger) or flip (eq. 8, every tick); lip or flip
    trigger:
      margin_m: 0.005  # m, the ICP's excess beyond the rectangle's edge that fires; a finite number >= 0
      hysteresis_m: 0.004  # m, a request is withdrawn below margin_m - hysteresis_m; a finite number >= 0
      min_ticks: 3  # ticks, consecutive ticks above margin_m before firing; an integer in [1, 1000000000]
    limits:
      max_step_length_m: 0.3  # m, largest distance from the stance foot; a finite number > 0
      min_step_length_m: 0.1  # m, smallest distance from the stance foot; a finite number >= 0
      min_feet_distance_m: 0.12  # m, the feet's smallest centre-to-centre distance; a finite number >= 0
      min_lateral_offset_m: 0.1  # m, the swing foot stays this far on its own side of the stance foot (may be < 0); a finite number
      allow_crossing: false  # ignore min_lateral_offset_m
      max_forward_m: 0.2  # m, the leg's reach forward of the stance point; a finite number > 0
      max_backward_m: 0.2  # m, the leg's reach backward; a finite number > 0
    swing:
      step_time_s: 0.55  # s, T: lift-off to planned touchdown; a finite number in [0.1, 2]
      swing_height_m: 0.04  # m, apex above the line start -> target; a finite number in [0, 0.2)
      freeze_before_landing_s: 0.08  # s, the target is held over the last part of the swing (< step_time_s); a finite number in [0, 3600]
      late_descent_mps: 0.05  # m/s, downward speed after T until touchdown; a finite number >= 0
    min_swing_fraction: 0.4  # contact before this fraction of the step time is a stumble; a finite number in (0, 1)
    cop_margin_m: 0.01  # m, the stance CoP this far inside the control rectangle during the swing; a finite number >= 0
    stance_toe_inset_m: 0.01  # m, the stance sole's toe bound this far further in during the swing; a finite number >= 0
    stance_outer_widen_m: 0.02  # m, on one foot its outer bound this far further out; a finite number >= 0
    steer_icp_to_swing_side: true  # the CoP on the outer edge while the no-crossing line clamps the target
    capture_lead_s: 0.1  # s, the capture point is predicted this long after the planned touchdown; a finite number in [0, 3600]
    trigger_angular_momentum_gain: 1  # the trigger watches the ICP plus this times the angular momentum's equivalent (0: the ICP alone); a finite number >= 0
    max_late_s: 0.3  # s, no touchdown by T + this: safe stop; a finite number in [0, 3600]
    kinematic_touchdown_height_m: 0.01  # m, touchdown from kinematics (the swing F/T unusable) at this sole height; a finite number in [0, 0.05)
    load_duration_s: 0.05  # s, the landed foot's load bound ramps up; a finite number in (0, 3600]
    recentre_duration_s: 1.5  # s, the CoM goes to the middle of the feet over this; a finite number in (0, 3600]
    touchdown_capture_s: 0.4  # s, the CoM comes to rest over the touchdown ICP first (< recentre_duration_s); a finite number in [0, 3600]
    posture_from_ik: true  # the legs' postural references from IK
    com_from_ik_filter: true  # at touchdown the CoM reference from the minimum-jerk filter to the IK posture's CoM
    com_filter_duration_s: 1  # s, that filter's 90% time; a finite number in (0, 3600]
    two_feet:
      enabled: true  # step from two feet and after a touchdown (false: one foot only)
      max_shift_s: 0.25  # s, the weight shift onto the stance foot's longest time; a finite number in [0, 2]
      unload_s: 0.05  # s, the swing foot's load ramps to zero over this; a finite number in (0, 1]
      min_double_support_s: 0.1  # s, after a touchdown the next step waits this long; a finite number in [0, 3600]
      min_gain_m: 0.01  # m, a step must leave the capture point this much nearer than balancing alone; a finite number in [0, 1]
    adaptive_step_time: false  # the step time chosen per step in [min_step_time_s, swing.step_time_s]
    min_step_time_s: 0.3  # s, the shortest step time (adaptive); a finite number in [0.1, 2]
    step_time_margin_m: 0.02  # m, the reachable set shrinks by this for the step time's choice; a finite number in [0, 0.1]
  safety:
    hold_kp_legs_torso_Nmprad: 400  # N m/rad, the safe stop's position hold of the legs and the torso; a finite number >= 0
    hold_kd_legs_torso_Nmsprad: 10  # N m s/rad, its damping; a finite number >= 0
    hold_kp_arms_Nmprad: 100  # N m/rad, the hold of the arms; a finite number >= 0
    hold_kd_arms_Nmsprad: 3  # N m s/rad, its damping; a finite number >= 0
    max_failed_ticks: 20  # ticks, consecutive QP or torque failures before the safe stop; an integer in [0, 1000000000]
    max_invalid_input_ticks: 20  # ticks, a joint or the IMU invalid or stale this long is ridden through, then lost; an integer in [0, 1000000000]
    min_com_height_m: 0.35  # m, the CoM below this: fall; a finite number > 0
    max_tilt_rad: 0.6  # rad, base tilt beyond this: fall; a finite number > 0
startup:
  interface:
    reply_timeout_s: 0.02  # s, per request; a finite number > 0
    attempts: 3  # requests per stage before the sequence fails; an integer in [1, 1000000000]
    streams_timeout_s: 0.1  # s, after CONTROLLER_RUN every board's periodic frames must be seen; a finite number > 0
    joint_mode: torque  # the joint boards' mode when the start-up is done (the crane start-up: position); torque or position
    min_protocol_minor: 0  # the lowest protocol minor version every board must speak (the crane start-up: 1); an integer in [0, 255]
  crane:
    enabled: true  # the crane start-up (homing, F/T calibration, lowering); false: straight to torque mode
    home_rad: [-0.052359877559829883, 0, 0, -0.62779493194236025, 0.52307517682270055, 0.0010471975511965976, 0.87266462599716477, -0.62779493194236025, 0.52307517682270055, 0.0010471975511965976, 0.87266462599716477, 0.20943951023931953, 0.087266462599716474, 0, -0.17453292519943295, -0.027925268031909273, -0.087266462599716474, 0.20943951023931953, 0.087266462599716474, 0, -0.17453292519943295, -0.027925268031909273, -0.087266462599716474]  # rad, the homing target in the model's joint order; each a finite number
    homing_speed_radps: 0.2  # rad/s, POSITION_MOVE's reference speed; a finite number in (0, 2]
    homing_tolerance_rad: 0.01  # rad, every joint within this of home; a finite number > 0
    still_radps: 0.05  # rad/s, and slower than this; a finite number > 0
    homing_settle_s: 0.3  # s, for this long; a finite number in [0, 3600]
    homing_timeout_s: 20  # s, from the start of homing (> homing_settle_s); a finite number in (0, 3600]
    calibration:
      samples: 1000  # ticks averaged; an integer in [10, 1000000000]
      max_stale_s: 0.02  # s, a source older than this in any sample refuses; a finite number in (0, 3600]
      quaternion_norm_tolerance: 0.01  # | |q| - 1 | above this: the IMU sample is invalid; a finite number in (0, 0.5)
      max_force_std_N: 2  # N, standard deviation per axis of each foot's force; a finite number > 0
      max_torque_std_Nm: 0.1  # N m, standard deviation per axis of each foot's torque; a finite number > 0
      max_tilt_std_rad: 0.005  # rad, standard deviation per axis of the IMU's gravity direction; a finite number > 0
      max_gyro_rms_radps: 0.05  # rad/s, RMS of |angular velocity|; a finite number > 0
      max_joint_velocity_rms_radps: 0.05  # rad/s, RMS of each joint's velocity; a finite number > 0
      max_joint_range_rad: 0.005  # rad, each joint's max - min position; a finite number > 0
      max_offset_force_N: 50  # N, |offset force| of a free foot (more: the foot touches something); a finite number > 0
      max_offset_torque_Nm: 5  # N m, |offset torque| of a free foot; a finite number > 0
    ground_load_fraction: 0.9  # the feet carry this fraction of the weight: on the ground; a finite number in (0, 1]
    still_gyro_radps: 0.05  # rad/s, the IMU's angular speed below this; a finite number > 0
    ground_settle_s: 0.3  # s, for this long; a finite number in [0, 3600]
    ground_timeout_s: 300  # s, the operator has this long to lower the crane (> ground_settle_s); a finite number in (0, 3600]
  safe_stop_switch_delay_s: 0  # s, the controller's torque hold alone before the boards are switched to position hold; a finite number in [0, 3600]
  safe_stop_hold_speed_radps: 0.2  # rad/s, POSITION_MOVE's reference speed to the hold posture; a finite number in (0, 2]
runner:
  realtime:
    lock_memory: true  # mlockall(MCL_CURRENT | MCL_FUTURE)
    prefault_stack_bytes: 524288  # bytes of stack touched once (0: none); an integer in [0, 1073741824]
    prefault_heap_bytes: 0  # bytes of heap made resident up front (0: none); an integer in [0, 17179869184]
    priority: 80  # SCHED_FIFO priority (0: leave the scheduler alone); an integer in [0, 99]
    cpu: -1  # pin the control thread to this CPU (-1: leave the affinity alone); an integer in [-1, 4095]
    required: false  # a refused real-time step is an error instead of a warning
  overrun:
    policy: strict  # strict: overruns past the limits are a fault (the robot); lenient: count and skip; lenient or strict
    max_consecutive_overruns: 2  # strict: this many overruns in a row are tolerated; an integer in [0, 1000000000]
    hard_deadline_ns: 900000  # ns, a tick ending later than this after its release is a deadline miss (0: none); an integer in [0, 1000000000]
  duration_s: 0  # s, > 0: safe stop after this long (0: until stopped); a finite number in [0, 10000000]
  time_scale: 1  # wall-clock time per controller time (above 1 only with every bus vcan or shared memory: a time-dilated SIL run); a finite number in [1, 1000]
  supported: false  # the robot is held: the shut-down may idle the boards
  exit_holding_after_s: 5  # s, in position hold without support this long, then return; a finite number in [0, 3600]
  csv_path: ""  # the state log (CSV; "": none)
  csv_every: 10  # a state record every this many periods; an integer in [1, 1000000000]
  candump_path: ""  # the frames the host sent and received (candump -l; "": none)
