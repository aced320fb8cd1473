// Parameters of the balancing controller (control/controller.hpp). Defaults are the ones tuned in
// simulation for the 1 kHz profile; docs/decisions.md says where they come from.
#pragma once

#include "control/capture_point.hpp"
#include "control/config_fields.hpp"
#include "control/contact_wrench_problem.hpp"
#include "control/estimator.hpp"
#include "control/foot_placement.hpp"
#include "control/step_trigger.hpp"
#include "control/swing_trajectory.hpp"

namespace icub::control {

// Desired momentum rate (paper II-D): linear from a PID on the CoM with the reference's
// acceleration as feed-forward; angular from a damping on the angular momentum about the CoM, a
// stiffness on the base's orientation error and, optionally, the angular momentum's integral
// (Nava et al. 2016). The orientation term stands in for the integral: with the soles and the
// momentum fixed nothing else holds the base's orientation; without it the pelvis rolls on one
// foot until the stance hip roll is within 1.3 deg of its stop (simulation).
struct MomentumGains {
  double com_kp_1ps2 = 50.0;  // 1/s^2 (times the mass)
  double com_kd_1ps = 14.0;   // 1/s
  // Without the IMU (EstimatedState::base_from_feet) the CoM velocity comes from the joints
  // alone and misses the feet's rocking on the ground; at full damping that error pumps a
  // lateral sway (docs/decisions.md). 1/s.
  double com_kd_without_imu_1ps = 7.0;
  double com_ki_1ps3 = 0.0;                  // 1/s^3
  double angular_kd_1ps = 4.0;               // 1/s on h_ang
  double base_orientation_kp_Nmprad = 50.0;  // N m per rad of base orientation error
  // The same on two feet, where the stance holds the base better: the stiffer value there costs
  // CoP tracking (the QP's CoP led the measured one by 4.5 mm on a lateral sway). Gain scheduled
  // by phase as the iCub balancing controllers do, blended over the CoM shift.
  double base_orientation_kp_two_feet_Nmprad = 10.0;
  double angular_ki_1ps2 = 0.0;  // 1/s^2 on the integral of h_ang
};

// Postural task in the null space of the sole tasks (control/whole_body_torques.hpp): tau_0 =
// h_j - J_j^T f + M_jj (-kp (q - q_ref) - kd qdot), q_ref the posture at activation.
struct PosturalGains {
  double kp_1ps2 = 10.0;
  double kd_1ps = 6.0;
  // The torque problem's metric W: the legs meet the sole tasks, the torso and arms (100x
  // heavier) keep their postural torques.
  double weight_legs = 1.0;
  double weight_upper_body = 100.0;
};

// Feedback on a sole in contact: its acceleration task is -kd v - kp (orientation error to the
// foot lying flat), instead of zero: the contact constraint alone does not correct a foot that
// starts to roll.
struct ContactFeedbackGains {
  double kp_1ps2 = 25.0;
  // No velocity term: the sole velocities are those of the legged odometry, which takes the
  // base velocity from the same feet; a damping on them made the torques chatter in simulation.
  double kd_1ps = 0.0;
};

// Feed-forward compensation of the legs' viscous friction, tau += fraction * D qdot with D the
// model's damping (URDF <dynamics damping>, 1 N m s/rad on iCub). Off by default: with the
// filtered (9 ms late) velocity it makes the leg torques step by up to 1.9 N m per tick, and on
// the light arm joints (hence legs only) it removed their damping and they oscillated.
struct FrictionCompensation {
  double viscous_fraction = 0.0;
};

// Motion task of a sole out of contact (its position and orientation), a critically damped
// PD. 400 1/s^2 let the sole lag its reference by 1.4 cm
// while landing, the touchdown came 70 ms late and the ICP ran past the new foot.
struct SwingGains {
  double kp_1ps2 = 1600.0;
  double kd_1ps = 80.0;
};

// A swinging leg's knee near straight (iCub's knee bends negative; it extends 4 deg past
// straight): the leg's length along the hip-ankle line is then the sole task's singular direction,
// and the torque problem hands that direction to a knee flexion task instead (SoleRowToJoint,
// control/whole_body_torques.hpp), fully below full_flexion_rad of flexion, blended out by
// free_flexion_rad. The knee's PD tracks a reference from its own state at engagement to
// free_flexion_rad (the minimum-jerk filter, flexion_time_s), so the torques do not jump when
// the task takes over. In a step only up to mid-swing: the landing leg may need its full reach.
// Without it, a lift that starts within 0.01 rad of straight drove the knee through straight into
// its stop (docs/decisions.md).
struct KneeGuardConfig {
  bool enabled = true;
  double full_flexion_rad = 0.05;
  double free_flexion_rad = 0.15;
  double flexion_time_s = 0.25;
  double kp_1ps2 = 1600.0;
  double kd_1ps = 80.0;
};

// The paper's set-up sequence: two feet -> CoM over the stance foot -> unload -> lift -> one foot.
struct SequenceConfig {
  double shift_duration_s = 2.0;   // CoM moves over the stance foot (minimum jerk)
  double unload_duration_s = 1.0;  // the swing foot's normal force ramps to zero
  double lift_duration_s = 1.0;    // the swing foot rises (minimum jerk)
  double lift_height_m = 0.05;
  // Where the CoM goes, in the stance sole frame (x forward, y toward its outer side: the left
  // sole's +y, the right sole's -y): the centre of the control rectangle.
  double com_target_x_m = 0.025;
  double com_target_y_m = 0.0;
  // The CoM goes down by this much on the way: moving the pelvis over the stance foot stretches
  // the other leg by about d^2 / 2L (11 mm for d = 0.1 m), more than the home posture's bent knee
  // allows (iCub's knee extends 4 deg past straight); without it the swing knee hits its stop.
  // 0.02 leaves the swing knee within 0.02 rad of straight at lift-off, where the knee guard
  // takes it (docs/decisions.md).
  double com_lowering_m = 0.02;
  // A source lost on one foot (SafetyConfig::max_invalid_input_ticks): the lifted foot goes
  // straight back down where it lifted off over this, s, while the support it makes there holds
  // the capture point predicted for its touchdown; a step to the capture point where it does
  // not (Controller::put_down()).
  double put_down_s = 0.3;
};

// Stepping from two feet and after a touchdown (control/step_plan.hpp): when the ICP leaves the
// feet's support polygon and a step would help, a weight shift onto the stance foot, a short
// unload of the swing foot, then the step.
struct TwoFeetStepConfig {
  bool enabled = true;
  // The weight shift (the CoP on the swing foot's outer edge) ends when the ICP is over the
  // stance foot, at the latest after this, s (the plan counts it).
  double max_shift_s = 0.25;
  double unload_s = 0.05;  // the swing foot's load ramps to zero over this, s
  // After a touchdown the next step waits this long: the landed foot takes its load, s.
  double min_double_support_s = 0.1;
  // A step is taken only when its support at touchdown leaves the capture point this much
  // nearer than balancing alone would, m (from one foot too).
  double min_gain_m = 0.01;
};

template <class V>
void visit(V& v, TwoFeetStepConfig& c) {
  using namespace config;
  v.flag("enabled", c.enabled, "step from two feet and after a touchdown (false: one foot only)");
  v.number("max_shift_s", c.max_shift_s, "s, the weight shift onto the stance foot's longest time",
           closed(0.0, 2.0));
  v.number("unload_s", c.unload_s, "s, the swing foot's load ramps to zero over this",
           open_closed(0.0, 1.0));
  v.number("min_double_support_s", c.min_double_support_s,
           "s, after a touchdown the next step waits this long", closed(0.0, 3600.0));
  v.number("min_gain_m", c.min_gain_m,
           "m, a step must leave the capture point this much nearer than balancing alone",
           closed(0.0, 1.0));
}

// The stepping strategy on one foot (paper III): the trigger on the ICP leaving the stance
// foot's control rectangle (the CoP's reach), the target from eq. 7 (LIP, at the trigger) or eq. 8
// (FLIP, every tick) clamped to the reachable set, the swing reference, touchdown and recentring.
struct StepConfig {
  bool enabled = true;
  PlacementModel model = PlacementModel::kFlip;
  StepTriggerConfig trigger;
  StepLimits limits;
  SwingConfig swing;
  // Touchdown is the swing foot's contact (the estimator's hysteresis) once this fraction of
  // the step time has passed; earlier contact is taken as a stumble and ignored.
  double min_swing_fraction = 0.4;
  // During the swing the CoM falls about the stance CoP nearest the ICP, this far inside the
  // control rectangle (the QP's CoP bound), m.
  double cop_margin_m = 0.01;
  // The stance sole's CoP bounds, m: during the swing the toe bound this far further in
  // (with the QP's CoP at contact.cop_rectangle's x_max, 6.5 mm from the physical toe, the heel
  // unloaded within 0.1 s of a forward push and the foot rolled onto its toe: the swing sole then
  // hung 1 cm above the ground); on one foot (lift, balance, swing) the outer side (away from
  // the other foot; the physical box reaches 0.041 m there) this far further out, for the QP,
  // the trigger and the plan alike (one_foot_rectangle()). 0.02 leaves 1 mm to the simulator's
  // box edge: on a real sole leave several (at 0.015, forward at T 0.3 s falls from 14.8 to
  // 14.2 N s).
  double stance_toe_inset_m = 0.01;
  double stance_outer_widen_m = 0.02;
  // While the target is clamped by the no-crossing line (a forward push: the capture point lies
  // in front of the stance foot, where the swing foot cannot land) the CoM falls about the stance
  // CoP on the outer edge, which moves the ICP toward the swing foot's side during the swing.
  bool steer_icp_to_swing_side = true;
  // The capture point is predicted this long after the planned touchdown: the ICP diverges
  // until the landed foot carries load (tracking lag, the load ramp), s.
  double capture_lead_s = 0.1;
  // The trigger watches the ICP plus this times the angular momentum's equivalent, (L x e_z) /
  // (m z0 w0) (control/controller.cpp); 0: the ICP alone, as in the paper. A forward push is
  // first taken up by trunk rotation, which the ICP alone does not see: with 0 forward pushes
  // are never stepped (the trunk pitches past the fall limit with the ICP still in the foot).
  double trigger_angular_momentum_gain = 1.0;
  double max_late_s = 0.3;  // no touchdown by T + this: safe stop (kFaultStepTimeout)
  // With the swing foot's F/T unusable (Command::degraded), touchdown is taken from
  // kinematics: from the step time T on, once the swing sole's estimated height over the stance
  // sole is at most this, m (flat ground). In simulation the soles differ by 5-7 mm at the first
  // true contact (the loaded stance foot sinks into the contact): at 3 mm the touchdown came
  // 31-42 ms after T, at 6-12 mm at T (tests/control/ft_degradation_test.cpp).
  double kinematic_touchdown_height_m = 0.01;
  // The landed foot's normal-force bound ramps up over this, s. 0.15 s let the ICP run on past
  // the landed toe on forward steps while the stance foot still carried the load.
  double load_duration_s = 0.05;
  double recentre_duration_s = 1.5;  // the CoM goes to the middle of the feet over this
  // For this long after touchdown the CoM reference is the LIP with its CoP at the ICP of the
  // touchdown, from the CoM's own state: the CoM comes to rest over that point (time constant
  // 1 / w0) with no braking toward the middle of the feet; then the recentring starts from the
  // reference's state for the rest of recentre_duration_s. 0: the recentring at touchdown.
  double touchdown_capture_s = 0.4;
  // The legs' postural references from inverse kinematics (control/leg_ik.hpp) with the pelvis
  // upright: during the swing, for the stance sole and the swing reference; at touchdown, the
  // resting posture with the base placed for the recentred CoM. Off: the postural references
  // stay the one-foot posture (the pelvis rests rolled after a wide step).
  bool posture_from_ik = true;
  // At touchdown the CoM reference is the minimum-jerk filter's response (control/
  // min_jerk_filter.hpp, from the CoM's own position and velocity) to the CoM of that resting
  // posture (forward kinematics of the joint references); off: a quintic to the middle of the
  // feet. The filter reaches 90% at this time, s.
  bool com_from_ik_filter = true;
  double com_filter_duration_s = 1.0;
  TwoFeetStepConfig two_feet;
  // The step time chosen per step, at the trigger: the nominal swing.step_time_s unless the
  // capture point it predicts (with capture_lead_s) lies outside the reachable set shrunk by
  // step_time_margin_m, then the longest time in [min_step_time_s, nominal] whose capture point
  // lies inside it (10 ms steps), else min_step_time_s. Off: always the nominal.
  bool adaptive_step_time = false;
  double min_step_time_s = 0.3;
  double step_time_margin_m = 0.02;
};

// Safe stop: a joint position hold around the posture at entry, its feed-forward the static
// torques of that posture (gravity and the contact wrenches distributed over the feet in
// contact), with stiffness K and damping per joint group. Never zero torque: boards in idle drop
// the robot. K must exceed the posture's gravity stiffness (model/gravity_stiffness.hpp: about
// 250 N m/rad at the home posture with one foot fixed, docs/FAULTS.md); the arms, light and
// loaded little by gravity, take a softer gain that the estimator's velocity delay keeps stable.
struct SafetyConfig {
  double hold_kp_legs_torso_Nmprad = 400.0;
  double hold_kd_legs_torso_Nmsprad = 10.0;
  double hold_kp_arms_Nmprad = 100.0;
  double hold_kd_arms_Nmsprad = 3.0;
  int max_failed_ticks = 20;  // consecutive QP or torque failures before the safe stop
  // Ride-through: a joint or the IMU invalid or stale for this many consecutive ticks is ridden
  // through on its last good value; one more and the source is lost (docs/FAULTS.md): a leg or
  // torso joint is the safe stop; an arm joint or the IMU is not (the arm holds, the base comes
  // from the feet's kinematics) but ends stepping: a lifted foot is put down, a step under way
  // finishes, and the robot stands on two feet. An F/T degrades and never stops. 20 ticks =
  // 20 ms at 1 kHz.
  int max_invalid_input_ticks = 20;
  double min_com_height_m = 0.35;  // below: fall
  double max_tilt_rad = 0.6;       // base tilt beyond: fall
};

struct ControllerConfig {
  double period_s = 0.001;
  // Activation gain ramp (crane start-up, docs/design.md), s, in [0, 600]; 0: off, the gains
  // at full from activate(). > 0: the feedback gains scale by s(t) = 10 u^3 - 15 u^4 + 6 u^5, u = t
  // / gain_ramp_s from activate() (Controller::gain_scale()), rounded to whole periods: at s = 0
  // the command is the feed-forward alone, gravity compensation of the standing robot with the
  // contact wrenches the QP distributes, so the switch to torque mode does not jump; the profile's
  // zero slope at both ends gives no kink in the torques' rate either. Scaled: the CoM PID, the
  // angular-momentum damping and integral, the base-orientation stiffness, the postural PD, the
  // soles' contact feedback and the viscous friction compensation (it cancels the joints' own
  // damping, the only damping left while the gains are low). Not scaled: the references'
  // feed-forward, the swing gains (no swing during the ramp) and the safe stop's hold. A one-foot
  // request (and so stepping) waits until the ramp has ended: stepping needs the full gains, and a
  // push during the ramp is a fault case the fall detection handles.
  double gain_ramp_s = 0.0;
  EstimatorConfig estimator;
  ContactParameters contact;
  MomentumGains momentum;
  PosturalGains postural;
  ContactFeedbackGains contact_feedback;
  SwingGains swing;
  KneeGuardConfig knee_guard;
  FrictionCompensation friction;
  SequenceConfig sequence;
  StepConfig step;
  SafetyConfig safety;
};

// The control rectangle on one foot, the left sole's (model::for_foot mirrors it): the contact
// rectangle with its outer side StepConfig::stance_outer_widen_m further out.
inline model::FootRectangle one_foot_rectangle(const ControllerConfig& c) noexcept {
  model::FootRectangle r = c.contact.cop_rectangle;
  r.y_max += c.step.stance_outer_widen_m;
  return r;
}

// The field lists (control/config_fields.hpp). Rules relating fields stay in Controller's
// constructor (control/controller.cpp), which names them the same way.

template <class V>
void visit(V& v, MomentumGains& c) {
  using namespace config;
  v.number("com_kp_1ps2", c.com_kp_1ps2, "1/s^2 (times the mass), the CoM's stiffness",
           non_negative());
  v.number("com_kd_1ps", c.com_kd_1ps, "1/s (times the mass), the CoM's damping", non_negative());
  v.number("com_kd_without_imu_1ps", c.com_kd_without_imu_1ps,
           "1/s (times the mass), the CoM's damping while the base comes from the feet",
           non_negative());
  v.number("com_ki_1ps3", c.com_ki_1ps3, "1/s^3 (times the mass), the CoM's integral",
           non_negative());
  v.number("angular_kd_1ps", c.angular_kd_1ps, "1/s, damping on the angular momentum",
           non_negative());
  v.number("base_orientation_kp_Nmprad", c.base_orientation_kp_Nmprad,
           "N m/rad, stiffness on the base orientation error on one foot", non_negative());
  v.number("base_orientation_kp_two_feet_Nmprad", c.base_orientation_kp_two_feet_Nmprad,
           "N m/rad, the same on two feet", non_negative());
  v.number("angular_ki_1ps2", c.angular_ki_1ps2, "1/s^2, on the angular momentum's integral",
           non_negative());
}

template <class V>
void visit(V& v, PosturalGains& c) {
  using namespace config;
  v.number("kp_1ps2", c.kp_1ps2, "1/s^2, the postural task's stiffness", non_negative());
  v.number("kd_1ps", c.kd_1ps, "1/s, its damping", non_negative());
  v.number("weight_legs", c.weight_legs, "the torque problem's weight of the leg joints",
           positive());
  v.number("weight_upper_body", c.weight_upper_body, "the same for the torso and arms", positive());
}

template <class V>
void visit(V& v, ContactFeedbackGains& c) {
  using namespace config;
  v.number("kp_1ps2", c.kp_1ps2, "1/s^2, a sole in contact back to lying flat", non_negative());
  v.number("kd_1ps", c.kd_1ps, "1/s, damping of its velocity", non_negative());
}

template <class V>
void visit(V& v, FrictionCompensation& c) {
  using namespace config;
  v.number("viscous_fraction", c.viscous_fraction,
           "the fraction of the legs' viscous friction fed forward", closed(0.0, 1.0));
}

template <class V>
void visit(V& v, SwingGains& c) {
  using namespace config;
  v.number("kp_1ps2", c.kp_1ps2, "1/s^2, the swing sole's stiffness", non_negative());
  v.number("kd_1ps", c.kd_1ps, "1/s, its damping", non_negative());
}

template <class V>
void visit(V& v, KneeGuardConfig& c) {
  using namespace config;
  v.flag("enabled", c.enabled,
         "a swinging knee near straight: its flexion task takes the leg's length");
  v.number("full_flexion_rad", c.full_flexion_rad,
           "rad, bent less than this the knee task alone takes the leg's length", non_negative());
  v.number("free_flexion_rad", c.free_flexion_rad,
           "rad, bent more the sole task alone (> full_flexion_rad); the knee task's aim",
           open(0.0, 1.5));
  v.number("flexion_time_s", c.flexion_time_s,
           "s, the knee's reference reaches free_flexion_rad over this (minimum jerk)",
           open_closed(0.0, 10.0));
  v.number("kp_1ps2", c.kp_1ps2, "1/s^2, the knee task's stiffness", non_negative());
  v.number("kd_1ps", c.kd_1ps, "1/s, its damping", non_negative());
}

template <class V>
void visit(V& v, SequenceConfig& c) {
  using namespace config;
  v.number("shift_duration_s", c.shift_duration_s, "s, the CoM moves over the stance foot",
           open_closed(0.0, 3600.0));
  v.number("unload_duration_s", c.unload_duration_s, "s, the swing foot's load ramps to zero",
           open_closed(0.0, 3600.0));
  v.number("lift_duration_s", c.lift_duration_s, "s, the swing foot rises",
           open_closed(0.0, 3600.0));
  v.number("lift_height_m", c.lift_height_m, "m, how high", closed_open(0.0, 0.3));
  v.number("com_target_x_m", c.com_target_x_m,
           "m, the CoM's target in the stance sole frame, x (inside contact.cop_rectangle)",
           finite());
  v.number("com_target_y_m", c.com_target_y_m,
           "m, y toward the stance foot's outer side (inside contact.cop_rectangle)", finite());
  v.number("com_lowering_m", c.com_lowering_m, "m, the CoM goes down by this on the way",
           closed_open(0.0, 0.15));
  v.number("put_down_s", c.put_down_s,
           "s, a source lost on one foot: the lifted foot straight back down over this",
           closed(0.1, 2.0));
}

template <class V>
void visit(V& v, StepConfig& c) {
  using namespace config;
  v.flag("enabled", c.enabled, "step when the ICP leaves the foot (false: balance alone)");
  v.choice("model", c.model, {{"lip", PlacementModel::kLip}, {"flip", PlacementModel::kFlip}},
           "the placement model: lip (eq. 7, at the trigger) or flip (eq. 8, every tick)");
  v.section("trigger", c.trigger);
  v.section("limits", c.limits);
  v.section("swing", c.swing);
  v.number("min_swing_fraction", c.min_swing_fraction,
           "contact before this fraction of the step time is a stumble", open(0.0, 1.0));
  v.number("cop_margin_m", c.cop_margin_m,
           "m, the stance CoP this far inside the control rectangle during the swing",
           non_negative());
  v.number("stance_toe_inset_m", c.stance_toe_inset_m,
           "m, the stance sole's toe bound this far further in during the swing", non_negative());
  v.number("stance_outer_widen_m", c.stance_outer_widen_m,
           "m, on one foot its outer bound this far further out", non_negative());
  v.flag("steer_icp_to_swing_side", c.steer_icp_to_swing_side,
         "the CoP on the outer edge while the no-crossing line clamps the target");
  v.number("capture_lead_s", c.capture_lead_s,
           "s, the capture point is predicted this long after the planned touchdown",
           closed(0.0, 3600.0));
  v.number("trigger_angular_momentum_gain", c.trigger_angular_momentum_gain,
           "the trigger watches the ICP plus this times the angular momentum's equivalent "
           "(0: the ICP alone)",
           non_negative());
  v.number("max_late_s", c.max_late_s, "s, no touchdown by T + this: safe stop",
           closed(0.0, 3600.0));
  v.number("kinematic_touchdown_height_m", c.kinematic_touchdown_height_m,
           "m, touchdown from kinematics (the swing F/T unusable) at this sole height",
           closed_open(0.0, 0.05));
  v.number("load_duration_s", c.load_duration_s, "s, the landed foot's load bound ramps up",
           open_closed(0.0, 3600.0));
  v.number("recentre_duration_s", c.recentre_duration_s,
           "s, the CoM goes to the middle of the feet over this", open_closed(0.0, 3600.0));
  v.number("touchdown_capture_s", c.touchdown_capture_s,
           "s, the CoM comes to rest over the touchdown ICP first (< recentre_duration_s)",
           closed(0.0, 3600.0));
  v.flag("posture_from_ik", c.posture_from_ik, "the legs' postural references from IK");
  v.flag("com_from_ik_filter", c.com_from_ik_filter,
         "at touchdown the CoM reference from the minimum-jerk filter to the IK posture's CoM");
  v.number("com_filter_duration_s", c.com_filter_duration_s, "s, that filter's 90% time",
           open_closed(0.0, 3600.0));
  v.section("two_feet", c.two_feet);
  v.flag("adaptive_step_time", c.adaptive_step_time,
         "the step time chosen per step in [min_step_time_s, swing.step_time_s]");
  v.number("min_step_time_s", c.min_step_time_s, "s, the shortest step time (adaptive)",
           closed(0.1, 2.0));
  v.number("step_time_margin_m", c.step_time_margin_m,
           "m, the reachable set shrinks by this for the step time's choice", closed(0.0, 0.1));
}

template <class V>
void visit(V& v, SafetyConfig& c) {
  using namespace config;
  v.number("hold_kp_legs_torso_Nmprad", c.hold_kp_legs_torso_Nmprad,
           "N m/rad, the safe stop's position hold of the legs and the torso", non_negative());
  v.number("hold_kd_legs_torso_Nmsprad", c.hold_kd_legs_torso_Nmsprad, "N m s/rad, its damping",
           non_negative());
  v.number("hold_kp_arms_Nmprad", c.hold_kp_arms_Nmprad, "N m/rad, the hold of the arms",
           non_negative());
  v.number("hold_kd_arms_Nmsprad", c.hold_kd_arms_Nmsprad, "N m s/rad, its damping",
           non_negative());
  v.integer("max_failed_ticks", c.max_failed_ticks,
            "ticks, consecutive QP or torque failures before the safe stop", at_least(0));
  v.integer("max_invalid_input_ticks", c.max_invalid_input_ticks,
            "ticks, a joint or the IMU invalid or stale this long is ridden through, then lost",
            at_least(0));
  v.number("min_com_height_m", c.min_com_height_m, "m, the CoM below this: fall", positive());
  v.number("max_tilt_rad", c.max_tilt_rad, "rad, base tilt beyond this: fall", positive());
}

template <class V>
void visit(V& v, ControllerConfig& c) {
  using namespace config;
  v.number("period_s", c.period_s, "s, the control period (the topology's rate)",
           open_closed(0.0, 1.0));
  v.number("gain_ramp_s", c.gain_ramp_s,
           "s, the feedback gains ramp from 0 over this from activation (0: off)",
           closed(0.0, 600.0));
  v.section("estimator", c.estimator);
  v.section("contact", c.contact);
  v.section("momentum", c.momentum);
  v.section("postural", c.postural);
  v.section("contact_feedback", c.contact_feedback);
  v.section("swing", c.swing);
  v.section("knee_guard", c.knee_guard);
  v.section("friction", c.friction);
  v.section("sequence", c.sequence);
  v.section("step", c.step);
  v.section("safety", c.safety);
}

// The 100 Hz profile (the paper's controller rate; docs/design.md, one tick): the same gains, every
// period 10 ms. Tested in closed loop with the simulator at 100 Hz (tests/control/balance_test).
inline ControllerConfig controller_config_100hz() {
  ControllerConfig c;
  c.period_s = 0.01;
  c.estimator.period_s = 0.01;
  return c;
}

}  // namespace icub::control
