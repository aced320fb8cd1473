#include "control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/support_polygon.hpp"
#include "model/centroidal.hpp"
#include "model/crba.hpp"
#include "model/foot_geometry.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"

namespace icub::control {

const char* phase_name(Phase phase) noexcept {
  switch (phase) {
    case Phase::kStartup:
      return "startup";
    case Phase::kTwoFeetBalance:
      return "two_feet_balance";
    case Phase::kShiftCom:
      return "shift_com";
    case Phase::kUnloadSwing:
      return "unload_swing";
    case Phase::kLiftSwing:
      return "lift_swing";
    case Phase::kOneFootBalance:
      return "one_foot_balance";
    case Phase::kStep:
      return "step";
    case Phase::kTouchdown:
      return "touchdown";
    case Phase::kSafeStop:
      return "safe_stop";
  }
  return "unknown";
}

const char* step_time_reason_name(StepTimeReason reason) noexcept {
  switch (reason) {
    case StepTimeReason::kNominal:
      return "nominal";
    case StepTimeReason::kShortened:
      return "shortened";
    case StepTimeReason::kShortest:
      return "shortest";
    case StepTimeReason::kPutDown:
      return "put down";
  }
  return "unknown";
}

namespace {

constexpr int kLeft = 0;
constexpr int kRight = 1;
// model::kJointNames: torso 3, the arms 4 + 4, the legs 6 + 6.
constexpr int kFirstArmJoint = 3;
constexpr int kArmJoints = 8;
constexpr bool is_arm_joint(int j) noexcept {
  return j >= kFirstArmJoint && j < kFirstArmJoint + kArmJoints;
}

// The contact frame of a sole: its axes, origin on the contact plane below the sole origin.
model::Vec3 contact_origin(const model::Se3& X_WSole) noexcept {
  return X_WSole.p + X_WSole.R * model::Vec3(0.0, 0.0, -model::kSoleAboveContactPlane_m);
}

// A loaded sole's contact: its frame on the plane below it, the normal force at least f_min_N.
FootContact sole_contact(const model::Se3& X_WSole, double f_min_N) noexcept {
  FootContact c;
  c.active = true;
  c.R_WC = X_WSole.R;
  c.p_WC = contact_origin(X_WSole);
  c.f_min_N = f_min_N;
  c.f_max_N = std::numeric_limits<double>::infinity();
  return c;
}

// The sole lying flat with the heading it has.
model::Mat3 flat(const model::Mat3& R) noexcept {
  return Eigen::AngleAxisd(std::atan2(R(1, 0), R(0, 0)), model::Vec3::UnitZ()).toRotationMatrix();
}

// Rotation vector of R_a R_b^T (world), the orientation error of b towards a.
model::Vec3 rotation_error(const model::Mat3& R_a, const model::Mat3& R_b) noexcept {
  const Eigen::AngleAxisd aa(R_a * R_b.transpose());
  return aa.angle() * aa.axis();
}

using config::require;

// Configure-time checks: every field's rule (control/controller_config.hpp's field lists), then
// the rules that relate fields. Messages name the fields as the configuration files do.
void validate(const ControllerConfig& c) {
  config::check_fields("controller", c);
  require(std::abs(c.period_s - c.estimator.period_s) < 1e-12, "controller.estimator.period_s",
          "equal to controller.period_s");
  const model::FootRectangle& r = c.contact.cop_rectangle;
  const SequenceConfig& q = c.sequence;
  require(q.com_target_x_m > r.x_min && q.com_target_x_m < r.x_max,
          "controller.sequence.com_target_x_m",
          "inside controller.contact.cop_rectangle's x_min, x_max (m)");
  require(q.com_target_y_m > r.y_min && q.com_target_y_m < r.y_max,
          "controller.sequence.com_target_y_m",
          "inside controller.contact.cop_rectangle's y_min, y_max (m)");
  const StepConfig& st = c.step;
  require(2.0 * st.cop_margin_m < r.x_max - r.x_min && 2.0 * st.cop_margin_m < r.y_max - r.y_min,
          "controller.step.cop_margin_m",
          "less than half of controller.contact.cop_rectangle's sides (m)");
  require(st.stance_toe_inset_m + 2.0 * st.cop_margin_m < r.x_max - r.x_min,
          "controller.step.stance_toe_inset_m",
          "leaving the rectangle more than 2 controller.step.cop_margin_m (m)");
  require(st.touchdown_capture_s < st.recentre_duration_s, "controller.step.touchdown_capture_s",
          "< controller.step.recentre_duration_s (s)");
  const SwingConfig& sw = st.swing;
  require(sw.freeze_before_landing_s < sw.step_time_s,
          "controller.step.swing.freeze_before_landing_s",
          "< controller.step.swing.step_time_s (s)");
  require(!st.adaptive_step_time || (st.min_step_time_s <= sw.step_time_s &&
                                     sw.freeze_before_landing_s < st.min_step_time_s),
          "controller.step.min_step_time_s",
          "in (controller.step.swing.freeze_before_landing_s, controller.step.swing.step_time_s] "
          "(s)");
  require(c.knee_guard.full_flexion_rad < c.knee_guard.free_flexion_rad,
          "controller.knee_guard.full_flexion_rad",
          "< controller.knee_guard.free_flexion_rad (rad)");
  const StepLimits& sl = st.limits;
  require(sl.min_step_length_m < sl.max_step_length_m, "controller.step.limits.min_step_length_m",
          "< controller.step.limits.max_step_length_m (m)");
  require(sl.min_feet_distance_m < sl.max_step_length_m,
          "controller.step.limits.min_feet_distance_m",
          "< controller.step.limits.max_step_length_m (m)");
  require(sl.min_lateral_offset_m <= sl.max_step_length_m,
          "controller.step.limits.min_lateral_offset_m",
          "<= controller.step.limits.max_step_length_m (m)");
}

// Gains times the ramp's scale s (ControllerConfig::gain_ramp_s). Each gain times s, so that
// s = 1 gives the configured values bit for bit.
MomentumGains scaled(MomentumGains g, double s) noexcept {
  g.com_kp_1ps2 *= s;
  g.com_kd_1ps *= s;
  g.com_kd_without_imu_1ps *= s;
  g.com_ki_1ps3 *= s;
  g.angular_kd_1ps *= s;
  g.base_orientation_kp_Nmprad *= s;
  g.base_orientation_kp_two_feet_Nmprad *= s;
  g.angular_ki_1ps2 *= s;
  return g;
}

// The legs are the last 12 joints (model::kJointNames: torso 3, arms 4 + 4, legs 6 + 6).
model::JointVector posture_weights(const PosturalGains& g) noexcept {
  model::JointVector w = model::JointVector::Constant(g.weight_upper_body);
  w.tail<12>().setConstant(g.weight_legs);
  return w;
}

}  // namespace

Controller::Controller(const model::Model& model, const ControllerConfig& config)
    : model_(model),
      config_((validate(config), config)),
      estimator_(model, config.estimator),
      wrench_problem_(config.contact),
      torques_(posture_weights(config.postural)),
      trigger_(config.step.trigger),
      support_trigger_(config.step.trigger),
      step_swing_(config.step.swing),
      leg_ik_(model),
      com_filter_(config.step.com_filter_duration_s, config.period_s),
      knee_filter_(config.knee_guard.flexion_time_s, config.period_s) {
  if (config.gain_ramp_s > 0.0) {
    gain_ramp_ticks_ = std::max(1L, std::lround(config.gain_ramp_s / config.period_s));
  }
  const SafetyConfig& sc = config.safety;
  hold_kp_.setConstant(sc.hold_kp_legs_torso_Nmprad);
  hold_kd_.setConstant(sc.hold_kd_legs_torso_Nmsprad);
  hold_kp_.segment<kArmJoints>(kFirstArmJoint).setConstant(sc.hold_kp_arms_Nmprad);
  hold_kd_.segment<kArmJoints>(kFirstArmJoint).setConstant(sc.hold_kd_arms_Nmsprad);
  activate();
}

bool Controller::set_step_config(const StepConfig& step) {
  if (command_.phase == Phase::kStep || command_.phase == Phase::kTouchdown) return false;
  ControllerConfig c = config_;
  c.step = step;
  validate(c);
  config_ = c;
  trigger_ = StepTrigger(step.trigger);
  support_trigger_ = StepTrigger(step.trigger);
  step_swing_ = SwingTrajectory(step.swing);
  com_filter_ = MinJerkFilter<Eigen::Vector2d>(step.com_filter_duration_s, config_.period_s);
  return true;
}

namespace {
bool single_support(Phase p) noexcept {
  return p == Phase::kLiftSwing || p == Phase::kOneFootBalance || p == Phase::kStep;
}
}  // namespace

void Controller::activate() noexcept {
  if (single_support(command_.phase)) wrench_problem_.set_parameters(contact_before_step_);
  estimator_.reset();
  wrench_problem_.reset_warm_start();
  command_ = Command{};
  diag_ = ControllerDiagnostics{};
  tick_ = 0;
  gain_scale_ = gain_ramp_ticks_ > 0 ? 0.0 : 1.0;
  phase_start_tick_ = 0;
  one_foot_requested_ = false;
  requested_stance_ = model::Foot::kLeft;
  stance_ = model::Foot::kLeft;
  safe_stop_requested_ = false;
  knee_guard_engaged_ = false;
  initialised_ = false;
  com_offset_p_.setZero();
  com_offset_v_.setZero();
  com_offset_a_.setZero();
  com_error_integral_.setZero();
  h_ang_integral_.setZero();
  tau_last_good_.setZero();
  tau_hold_ff_.setZero();
  invalid_input_ticks_ = 0;
  two_feet_only_ = false;
  load_from_ = 0.0;
  trigger_.reset();
  support_trigger_.reset();
  reactive_ = false;
}

void Controller::set_com_offset(const model::Vec3& p, const model::Vec3& v,
                                const model::Vec3& a) noexcept {
  com_offset_p_ = p;
  com_offset_v_ = v;
  com_offset_a_ = a;
}

void Controller::enter(Phase phase) noexcept {
  // On one foot the stance sole's outer CoP bound goes StepConfig::stance_outer_widen_m further
  // out, in the swing its toe bound stance_toe_inset_m in. The rectangle is the left sole's
  // (model::for_foot): its y_max is either foot's outer side.
  const bool was_single = single_support(command_.phase), single = single_support(phase);
  if (single && !was_single) contact_before_step_ = wrench_problem_.parameters();
  if (single && (!was_single || (phase == Phase::kStep) != (command_.phase == Phase::kStep))) {
    ContactParameters p = contact_before_step_;
    p.cop_rectangle.y_max += config_.step.stance_outer_widen_m;  // one_foot_rectangle()
    if (phase == Phase::kStep) p.cop_rectangle.x_max -= config_.step.stance_toe_inset_m;
    wrench_problem_.set_parameters(p);
  } else if (!single && was_single) {
    wrench_problem_.set_parameters(contact_before_step_);
  }
  command_.phase = phase;
  phase_start_tick_ = tick_;
  if (phase == Phase::kSafeStop) hold_feedforward_at_entry();
}

void Controller::saturate(model::JointVector& tau) const noexcept {
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double limit = model_.torque_limit_Nm[j];
    tau[j] = std::isfinite(tau[j]) ? std::clamp(tau[j], -limit, limit) : 0.0;
  }
}

// The CoM target over the stance foot: the configured point of its sole frame (y toward its outer
// side), com_lowering_m below the initial CoM.
model::Vec3 Controller::com_over_stance_foot() const noexcept {
  const SequenceConfig& seq = config_.sequence;
  const model::Se3& X_WS = model::frame_pose(data_, model::sole_frame(stance_));
  model::Vec3 p =
      X_WS.p + X_WS.R * model::Vec3(seq.com_target_x_m,
                                    model::outer_side(stance_) * seq.com_target_y_m, 0.0);
  p.z() = com_initial_W_.z() - seq.com_lowering_m;
  return p;
}

// The trigger fired on one foot: plan the step from the swing sole's current position.
void Controller::start_step() noexcept {
  const model::Se3& X_WSw = model::frame_pose(data_, model::sole_frame(model::other(stance_)));
  if (!reactive_) {  // from two feet the trigger was the shift's start
    diag_.step_trigger_time_s = static_cast<double>(tick_) * config_.period_s;
    ++diag_.step_index;
  }
  reactive_ = false;
  put_down_ = false;
  trigger_.reset();
  support_trigger_.reset();
  enter(Phase::kStep);
  choose_step_time();
  update_step_target(-1.0);  // the prediction at the trigger (t = 0), before the swing starts
  step_swing_.start(X_WSw.p, step_target3_W_, step_time_);
}

// A source lost on one foot: the lifted foot goes straight back down where it lifted off, in
// SequenceConfig::put_down_s (the sooner on two feet the better), while the support it makes
// there holds the capture point predicted for its touchdown; otherwise (a push, an arm falling)
// a step to the capture point's placement, which the put-down turns into when that prediction
// leaves the support during it (update_step_target()). Without the IMU the ICP comes from the
// fixed-foot assumption, whose error on one foot is centimetres: the foot then goes straight
// down whatever the prediction says.
void Controller::put_down() noexcept {
  put_down_outside_ticks_ = 0;
  const bool needs_step = put_down_needs_step(0.0, config_.sequence.put_down_s);
  start_step();
  if (needs_step) return;
  put_down_ = true;
  const model::Se3& X_WS = model::frame_pose(data_, model::sole_frame(stance_));
  const model::Se3& X_WSw = model::frame_pose(data_, model::sole_frame(model::other(stance_)));
  step_time_ = config_.sequence.put_down_s;
  diag_.step_time_s = step_time_;
  diag_.step_time_reason = StepTimeReason::kPutDown;
  step_target3_W_ = model::Vec3(swing_start_W_.p.x(), swing_start_W_.p.y(), X_WS.p.z());
  step_swing_.start(X_WSw.p, step_target3_W_, step_time_, 0.0);
}

// Whether the put-down's support (the stance foot and the lifted one back at its lift-off pose)
// misses the capture point predicted for its touchdown (FLIP, with the trigger's angular
// momentum term and the capture lead), for StepTriggerConfig::min_ticks ticks in a row; t: the
// put-down's time so far, T its duration, s.
bool Controller::put_down_needs_step(double t, double T) noexcept {
  if (estimator_.state().base_from_feet) return false;
  const EstimatedState& est = estimator_.state();
  trigger_icp();
  const Eigen::Vector2d cp_W = flip_capture_point_at(
      diag_.trigger_icp_W, est.cop_W.head<2>(), est.omega0, T + config_.step.capture_lead_s, t);
  const SupportPolygon support =
      support_polygon_of(config_.contact.cop_rectangle, stance_,
                         planar_pose_of(model::frame_pose(data_, model::sole_frame(stance_))),
                         planar_pose_of(swing_start_W_));
  const bool outside = !(outside_distance(support, cp_W) <= config_.step.trigger.margin_m);
  put_down_outside_ticks_ = outside ? put_down_outside_ticks_ + 1 : 0;
  return put_down_outside_ticks_ >= config_.step.trigger.min_ticks;
}

// The step trigger on the stance foot, one tick (StepTrigger: debounced, hysteretic).
bool Controller::stance_trigger_fires() noexcept {
  trigger_icp();
  trigger_.update(model::for_foot(one_foot_rectangle(config_), stance_),
                  planar_pose_of(model::frame_pose(data_, model::sole_frame(stance_))),
                  diag_.trigger_icp_W);
  diag_.support = trigger_.geometry();
  return trigger_.stepping();
}

// The capture-point state of a prediction elapsed_s into a step of step_time_s (plus the lead).
CapturePointInputs Controller::capture_inputs(double elapsed_s, double step_time_s) const noexcept {
  const EstimatedState& est = estimator_.state();
  CapturePointInputs in;
  in.icp_W = est.icp_W;
  in.cop_W = est.cop_W.head<2>();
  in.omega0 = est.omega0;
  in.elapsed_s = elapsed_s;
  in.step_time_s = step_time_s + config_.step.capture_lead_s;
  return in;
}

// The reachable set shrunk by StepConfig::step_time_margin_m: where a capture point is "inside".
StepLimits Controller::shrunk_limits() const noexcept {
  StepLimits l = config_.step.limits;
  const double m = config_.step.step_time_margin_m;
  l.max_step_length_m -= m;
  l.max_forward_m -= m;
  l.max_backward_m -= m;
  l.min_step_length_m += m;
  l.min_feet_distance_m += m;
  l.min_lateral_offset_m += m;
  return l;
}

// In 10 ms steps, T = max(T_hi - 0.01 k, T_lo) for k = k_first, k_first + 1, ...: the first (the
// longest) whose capture point (in, at its elapsed time) lies inside the shrunk reachable set
// goes to T_s, and its k is returned; -1 when none does (T_s unchanged). At most
// (T_hi - T_lo) / 0.01 + 1 predictions.
int Controller::longest_step_time_inside(CapturePointInputs in, double T_hi, double T_lo,
                                         int k_first, double& T_s) const noexcept {
  const StepLimits shrunk = shrunk_limits();
  const model::FootRectangle rect = model::for_foot(config_.contact.cop_rectangle, stance_);
  const PlanarPose X_WS = planar_pose_of(model::frame_pose(data_, model::sole_frame(stance_)));
  const int n = static_cast<int>(std::ceil((T_hi - T_lo) / 0.01 - 1e-9));
  for (int k = k_first; k <= n; ++k) {
    const double T = std::max(T_hi - 0.01 * k, T_lo);
    in.step_time_s = T + config_.step.capture_lead_s;
    const StepPlacement p =
        predicted_step_target(PlacementModel::kFlip, in, rect, X_WS, stance_, shrunk);
    if (p.target.valid && !p.target.clamped) {
      T_s = T;
      return k;
    }
  }
  return -1;
}

// The swing, t into it: when the refined prediction (eq. 8) leaves the reachable set beyond the
// largest step (a push still under way at the trigger), the step lands earlier: the longest time,
// down to the shortest the swing can still make, whose capture point lies inside the shrunk set.
void Controller::shorten_step(double t) noexcept {
  const StepConfig& sc = config_.step;
  const StepTarget& target = placement_.target;
  if (!sc.adaptive_step_time || sc.model != PlacementModel::kFlip ||
      (command_.degraded & kDegradedPlacementLip) != 0 || step_swing_.target_frozen() ||
      !target.max_length_active) {
    return;
  }
  const double T_lo = std::max(sc.min_step_time_s, t + sc.swing.freeze_before_landing_s + 0.01);
  if (!(T_lo < step_time_ - 0.005)) return;
  double chosen = T_lo;
  longest_step_time_inside(capture_inputs(t, step_time_), step_time_, T_lo, 1, chosen);
  step_time_ = chosen;
  step_swing_.shorten(chosen);
  diag_.step_time_s = chosen;
  diag_.step_time_reason = StepTimeReason::kShortened;
}

// This step's T (StepConfig::adaptive_step_time), from the prediction at the trigger.
void Controller::choose_step_time() noexcept {
  const StepConfig& sc = config_.step;
  const double T_nom = sc.swing.step_time_s;
  step_time_ = T_nom;
  diag_.step_time_reason = StepTimeReason::kNominal;
  if (sc.adaptive_step_time) {
    // The LIP about the stance CoP nearest the ICP, where the swing holds it (the measured CoP
    // still lags at the trigger: eq. 8's first prediction is its shortest).
    CapturePointInputs in = capture_inputs(0.0, T_nom);
    in.cop_W = stance_cop_nearest_icp(false);
    step_time_ = sc.min_step_time_s;
    const int k = longest_step_time_inside(in, T_nom, sc.min_step_time_s, 0, step_time_);
    diag_.step_time_reason = k < 0    ? StepTimeReason::kShortest
                             : k == 0 ? StepTimeReason::kNominal
                                      : StepTimeReason::kShortened;
  }
  diag_.step_time_s = step_time_;
}

// The capture point at touchdown, the clamped target and (t >= 0) the swing reference's next
// sample. LIP: predicted once, at the trigger; FLIP: every tick with the measured CoP.
void Controller::update_step_target(double t) noexcept {
  const StepConfig& sc = config_.step;
  const model::Se3& X_WS = model::frame_pose(data_, model::sole_frame(stance_));
  // Held once the swing reference has frozen its target: the diagnostics then report the
  // target the foot lands on.
  const bool frozen = t >= 0.0 && step_swing_.target_frozen();
  if (put_down_ && t >= 0.0) {
    if (frozen || !put_down_needs_step(t, step_time_)) {
      diag_.step_target_W = step_target3_W_.head<2>();
      step_swing_.advance(config_.period_s, step_target3_W_);
      return;
    }
    put_down_ = false;  // a push: from here on a step to the capture point
  }
  // Without a usable F/T there is no measured CoP: the LIP (eq. 7, the CoP assumed at the stance
  // foot's centre) instead of the FLIP, predicted every tick from the ICP over the time left
  // (Command::degraded). Holding the last target instead stepped too short in simulation when
  // the F/T went at the trigger (FLIP's first prediction is the shortest) and the robot fell.
  const bool no_cop = (command_.degraded & kDegradedPlacementLip) != 0;
  const PlacementModel placement_model = no_cop ? PlacementModel::kLip : sc.model;
  if (t < 0.0 || ((sc.model == PlacementModel::kFlip || no_cop) && !frozen)) {
    const CapturePointInputs in = capture_inputs(std::max(t, 0.0), step_time_);
    const StepPlacement p = predicted_step_target(
        placement_model, in, model::for_foot(config_.contact.cop_rectangle, stance_),
        planar_pose_of(X_WS), stance_, sc.limits);
    if (p.target.valid) {
      placement_ = p;
      step_target3_W_ = model::Vec3(p.swing_sole_W.x(), p.swing_sole_W.y(), X_WS.p.z());
    }
  }
  diag_.capture_point_at_touchdown_W = placement_.capture_point_W;
  diag_.step_target_W = step_target3_W_.head<2>();
  diag_.step_clamped = placement_.target.clamped;
  if (t > 0.0) shorten_step(t);
  if (t >= 0.0) step_swing_.advance(config_.period_s, step_target3_W_);
}

// At touchdown: the resting posture for the CoM recentred between the feet (the base placed by
// IK for that CoM, the pelvis upright; X_WSole the soles, the landed one flat where it is) and the
// CoM reference's filter, started from the CoM's own state and aimed at that posture's CoM
// (forward kinematics of the joint references).
void Controller::rest_posture(const std::array<model::Se3, 2>& X_WSole) noexcept {
  const EstimatedState& est = estimator_.state();
  const StepConfig& sc = config_.step;
  const model::Se3 X_WRoot_guess{base_orientation_ref_, est.q.head<3>()};
  model::JointVector q_rest = q_posture_ref_;
  diag_.rest_posture = leg_ik_.solve_base_for_com(com_shift_.to, X_WRoot_guess, X_WSole[kLeft],
                                                  X_WSole[kRight], q_posture_ref_, q_rest);
  const bool usable = diag_.rest_posture.valid && diag_.rest_posture.com_residual_W.norm() < 0.01;
  if (sc.posture_from_ik && usable) q_posture_ref_ = q_rest;
  com_filter_target_ = usable ? Eigen::Vector2d(diag_.rest_posture.p_WCom.head<2>())
                              : Eigen::Vector2d(com_shift_.to.head<2>());
  com_filter_.reset(est.p_WCom.head<2>(), est.v_WCom.head<2>());
}

// Which sources are lost (bad past max_invalid_input_ticks) and what the controller does
// without them (docs/FAULTS.md): the leg and torso joints' count is the safe stop's; an arm
// joint or the IMU lost ends stepping; an F/T degrades the placement and the touchdown.
void Controller::watch_lost_sources() noexcept {
  const EstimatedState& est = estimator_.state();
  const int n_max = config_.safety.max_invalid_input_ticks;
  invalid_input_ticks_ = 0;
  bool arm_lost = false;
  for (int j = 0; j < model::kNumJoints; ++j) {
    const int n = est.joint_bad_ticks[static_cast<std::size_t>(j)];
    if (is_arm_joint(j)) {
      arm_lost = arm_lost || n > n_max;
    } else {
      invalid_input_ticks_ = std::max(invalid_input_ticks_, n);
    }
  }
  two_feet_only_ = two_feet_only_ || arm_lost || est.imu_bad_ticks > n_max;
  diag_.invalid_input_ticks = invalid_input_ticks_;
  std::uint32_t d = kDegradedNone;
  if (est.ft_bad_ticks[kLeft] > 0) d |= kDegradedLeftFt;
  if (est.ft_bad_ticks[kRight] > 0) d |= kDegradedRightFt;
  if (d != kDegradedNone && config_.step.model == PlacementModel::kFlip) {
    d |= kDegradedPlacementLip;
  }
  if (est.base_from_feet) d |= kDegradedImu;
  if (arm_lost) d |= kDegradedArmHeld;
  if (two_feet_only_) d |= kDegradedTwoFeetOnly;
  command_.degraded = d;
}

// Phase transitions and the CoM reference of this tick.
void Controller::update_references() noexcept {
  advance_phase(static_cast<double>(tick_ - phase_start_tick_) * config_.period_s);
  const double t = static_cast<double>(tick_ - phase_start_tick_) * config_.period_s;
  diag_.phase_time_s = t;
  diag_.stance = stance_;
  update_com_reference(t);
}

// The transitions out of the current phase, t its time so far (s).
void Controller::advance_phase(double t) noexcept {
  const EstimatedState& est = estimator_.state();
  const SequenceConfig& seq = config_.sequence;
  switch (command_.phase) {
    case Phase::kStartup:
      if (est.ready) enter(Phase::kTwoFeetBalance);
      break;
    case Phase::kTwoFeetBalance:
      if (two_feet_only_) one_foot_requested_ = false;
      watch_support_trigger();
      if (reactive_) break;
      if (one_foot_requested_ && !ramping()) {
        one_foot_requested_ = false;
        com_shift_.from = diag_.p_WCom_ref;
        stance_ = requested_stance_;
        com_shift_.to = com_over_stance_foot();
        com_shift_.duration_s = seq.shift_duration_s;
        enter(Phase::kShiftCom);
      }
      break;
    case Phase::kShiftCom:
      if (reactive_) {
        if (weight_shifted() || t >= config_.step.two_feet.max_shift_s) {
          unload_start_force_N_ = std::max(diag_.wrenches.w_C[swing()](2), 0.0);
          enter(Phase::kUnloadSwing);
        }
      } else if (two_feet_only_) {
        return_to_two_feet();
      } else if (t >= seq.shift_duration_s) {
        unload_start_force_N_ = std::max(diag_.wrenches.w_C[swing()](2), 0.0);
        enter(Phase::kUnloadSwing);
      } else {
        watch_support_trigger();
      }
      break;
    case Phase::kUnloadSwing:
      if (reactive_) {
        if (t >= config_.step.two_feet.unload_s) start_step();
      } else if (two_feet_only_) {
        return_to_two_feet();
      } else if (t >= seq.unload_duration_s) {
        swing_start_W_ = model::frame_pose(data_, model::sole_frame(model::other(stance_)));
        enter(Phase::kLiftSwing);
      }
      break;
    case Phase::kLiftSwing:
      if (two_feet_only_) {
        put_down();
      } else if (t >= seq.lift_duration_s) {
        enter(Phase::kOneFootBalance);
      } else if (config_.step.enabled) {
        watch_step_trigger();
      }
      break;
    case Phase::kOneFootBalance:
      if (two_feet_only_) {
        put_down();
      } else if (config_.step.enabled) {
        watch_step_trigger();
      }
      break;
    case Phase::kStep:
      watch_touchdown(t);
      break;
    case Phase::kTouchdown:
      if (t >= config_.step.two_feet.min_double_support_s) {
        watch_support_trigger();
        if (reactive_) break;
      }
      if (t >= config_.step.recentre_duration_s) {
        com_initial_W_ = com_shift_.to;
        if (config_.step.com_from_ik_filter) com_initial_W_.head<2>() = com_filter_target_;
        com_offset_p_.setZero();
        com_offset_v_.setZero();
        com_offset_a_.setZero();
        trigger_.reset();
        enter(Phase::kTwoFeetBalance);
      }
      break;
    case Phase::kSafeStop:
      break;
  }
}

// What the triggers watch: the ICP with the centroidal angular momentum L as an equivalent CoM
// velocity, x_cp + k (L x e_z) / (m z0 w0): balancing turns part of a push into trunk rotation,
// which the ICP alone does not see (forward pushes pitched the pelvis past the fall limit with
// the ICP still inside the foot).
void Controller::trigger_icp() noexcept {
  const EstimatedState& est = estimator_.state();
  const model::Vec3 L = data_.h_G.tail<3>();
  const double scale =
      config_.step.trigger_angular_momentum_gain / (data_.mass_kg * est.com_height_m * est.omega0);
  diag_.trigger_icp_W = est.icp_W + scale * Eigen::Vector2d(L.y(), -L.x());
}

StepPlanInputs Controller::plan_inputs(const std::array<bool, 2>& on_ground) const noexcept {
  const StepConfig& sc = config_.step;
  StepPlanInputs in;
  in.icp_W = diag_.trigger_icp_W;
  in.omega0 = estimator_.state().omega0;
  in.rectangle_left_sole = config_.contact.cop_rectangle;
  in.outer_widen_m = sc.stance_outer_widen_m;
  for (int i = 0; i < 2; ++i) {
    in.soles[static_cast<std::size_t>(i)] =
        planar_pose_of(model::frame_pose(data_, model::sole_frame(static_cast<model::Foot>(i))));
  }
  in.on_ground = on_ground;
  in.limits = sc.limits;
  // The plan asks whether any step helps: with the shortest step time it may take.
  in.step_time_s =
      (sc.adaptive_step_time ? sc.min_step_time_s : sc.swing.step_time_s) + sc.capture_lead_s;
  in.unload_s = sc.two_feet.unload_s;
  in.max_shift_s = sc.two_feet.max_shift_s;
  in.cop_margin_m = sc.cop_margin_m;
  in.min_gain_m = sc.two_feet.min_gain_m;
  in.min_double_support_s = sc.two_feet.min_double_support_s;
  return in;
}

void Controller::record_plan(const StepPlanInputs& in, const StepPlan& plan) noexcept {
  diag_.plan_step = plan.step;
  diag_.plan_excess_step_m = plan.excess_step_m;
  diag_.plan_excess_balance_m = plan.excess_balance_m;
  diag_.plan_excess_now_m = plan.excess_now_m;
  diag_.plan_steps_to_capture = plan.steps_to_capture;
  diag_.plan_inputs = in;
}

// No new step without its sources (an arm joint or the IMU lost) or while the gains ramp.
bool Controller::may_step() const noexcept {
  return config_.step.enabled && !two_feet_only_ && !ramping();
}

// One foot, stepping on: the trigger watches the ICP; while it is up the step starts once it
// would help (control/step_plan.hpp: not toward the stance foot's outer side, where the other
// foot cannot go).
void Controller::watch_step_trigger() noexcept {
  if (!stance_trigger_fires()) return;
  std::array<bool, 2> on_ground{};
  on_ground[static_cast<std::size_t>(stance_)] = true;
  const StepPlanInputs in = plan_inputs(on_ground);
  const StepPlan plan = plan_step(in);
  record_plan(in, plan);
  if (plan.step) start_step();
}

// Two feet (balancing, the operator's shift and unload, after a touchdown): the ICP outside the
// feet's support polygon, and a step that helps: the weight shift onto the plan's stance foot.
void Controller::watch_support_trigger() noexcept {
  if (!may_step() || !config_.step.two_feet.enabled) return;
  trigger_icp();
  const StepPlanInputs in = plan_inputs({true, true});
  const SupportPolygon feet = support_polygon(in.rectangle_left_sole, in.soles, in.on_ground);
  support_trigger_.update(outside_distance(feet, in.icp_W));
  if (!support_trigger_.stepping()) return;
  const StepPlan plan = plan_step(in);
  record_plan(in, plan);
  if (plan.step) start_reactive_step(plan);
}

void Controller::start_reactive_step(const StepPlan& plan) noexcept {
  // From a touchdown's recentring: its target is the standing CoM, as at its end.
  if (command_.phase == Phase::kTouchdown) {
    com_initial_W_ = com_shift_.to;
    if (config_.step.com_from_ik_filter) com_initial_W_.head<2>() = com_filter_target_;
  }
  stance_ = plan.stance;
  shift_cop_W_ = plan.shift_cop_W;
  reactive_ = true;
  diag_.step_trigger_time_s = static_cast<double>(tick_) * config_.period_s;
  ++diag_.step_index;
  trigger_.reset();
  enter(Phase::kShiftCom);
}

// The weight shift's end: the ICP over the stance foot (its lateral coordinate in the stance
// sole frame past the control rectangle's inner edge).
bool Controller::weight_shifted() const noexcept {
  const model::FootRectangle r = model::for_foot(config_.contact.cop_rectangle, stance_);
  const PlanarPose X_WS = planar_pose_of(model::frame_pose(data_, model::sole_frame(stance_)));
  const double side = model::outer_side(stance_);
  return side * X_WS.to_sole(estimator_.state().icp_W).y() >=
         std::min(side * r.y_min, side * r.y_max);
}

// The swing, t its time so far (s): touchdown once the swing foot is in contact, the safe stop
// when it is later than max_late_s.
void Controller::watch_touchdown(double t) noexcept {
  const EstimatedState& est = estimator_.state();
  const StepConfig& sc = config_.step;
  const double T = step_time_;
  // Contact from the estimator's F/T hysteresis; with the swing foot's F/T unusable (its contact
  // state frozen at the last good reading) from kinematics: the swing sole's estimated
  // height over the stance sole within kinematic_touchdown_height_m, from the planned step
  // time on (flat ground).
  const model::Foot sw = model::other(stance_);
  const std::uint32_t swing_ft = sw == model::Foot::kLeft ? kDegradedLeftFt : kDegradedRightFt;
  const bool kinematic_contact =
      (command_.degraded & swing_ft) != 0 && t >= T &&
      model::frame_pose(data_, model::sole_frame(sw)).p.z() -
              model::frame_pose(data_, model::sole_frame(stance_)).p.z() <=
          sc.kinematic_touchdown_height_m;
  if ((est.feet[swing()].in_contact || kinematic_contact) && t >= sc.min_swing_fraction * T) {
    touch_down();
  } else if (t > T + sc.max_late_s) {
    command_.faults |= kFaultStepTimeout;
    enter(Phase::kSafeStop);
  }
}

// Touchdown: load the swing foot, CoM to the middle of the feet's rectangle centres.
void Controller::touch_down() noexcept {
  const EstimatedState& est = estimator_.state();
  const StepConfig& sc = config_.step;
  std::array<model::Se3, 2> X_WSole;
  std::array<model::Vec3, 2> centre_W;
  for (int i = 0; i < 2; ++i) {
    const auto foot = static_cast<model::Foot>(i);
    const model::FootRectangle r = model::for_foot(config_.contact.cop_rectangle, foot);
    X_WSole[i] = model::frame_pose(data_, model::sole_frame(foot));
    centre_W[i] = X_WSole[i].act(model::Vec3(0.5 * (r.x_min + r.x_max), 0.5 * (r.y_min + r.y_max),
                                             -model::kSoleAboveContactPlane_m));
  }
  const int sw = swing();
  contact_orientation_ref_[sw] = flat(X_WSole[sw].R);
  // The CoM reference starts from the CoM's own state (it still moves) and comes to rest
  // at the middle of the feet (the min-jerk filter toward the resting posture's CoM, or a
  // quintic), so the PD does not brake against the motion.
  recentre_p0_ = est.p_WCom.head<2>();
  recentre_v0_ = est.v_WCom.head<2>();
  com_shift_.from = diag_.p_WCom_ref;
  com_shift_.to = 0.5 * (centre_W[kLeft] + centre_W[kRight]);
  com_shift_.to.z() = diag_.p_WCom_ref.z();
  com_shift_.duration_s = sc.recentre_duration_s;
  if (sc.posture_from_ik || sc.com_from_ik_filter) {
    X_WSole[sw].R = flat(X_WSole[sw].R);
    rest_posture(X_WSole);
  }
  // A put-down's ICP is the stance foot's (it never fired the trigger): nothing to capture, the
  // CoM held where its reference was; without the IMU the ICP estimate is too rough to aim at.
  capture_W_ = put_down_ ? Eigen::Vector2d(diag_.p_WCom_ref.head<2>()) : est.icp_W;
  recentre_started_ = false;
  diag_.touchdown_time_s = static_cast<double>(tick_) * config_.period_s;
  load_from_ = 0.0;
  enter(Phase::kTouchdown);
}

// A source lost while the CoM shifts or the swing foot unloads (both feet still on the ground):
// the touchdown's recentring, the swing foot's load ramping back from what it carries now.
void Controller::return_to_two_feet() noexcept {
  const double weight_N = data_.mass_kg * -model_.gravity_W.z();
  const double fz = std::clamp(diag_.wrenches.w_C[swing()](2), 0.0, weight_N);
  touch_down();
  load_from_ = fz / weight_N;
}

// The CoM reference (position, velocity, acceleration) of the phase, t its time so far (s).
void Controller::update_com_reference(double t) noexcept {
  switch (command_.phase) {
    case Phase::kStartup:
    case Phase::kTwoFeetBalance:
      diag_.p_WCom_ref = com_initial_W_ + com_offset_p_;
      diag_.v_WCom_ref = com_offset_v_;
      diag_.a_WCom_ref = com_offset_a_;
      break;
    case Phase::kShiftCom:
      if (reactive_) {
        lip_com_reference(shift_cop_W_);
        break;
      }
      // The target follows the stance foot's estimate: odometry drift moves both alike.
      com_shift_.to = com_over_stance_foot();
      com_shift_.sample(t, diag_.p_WCom_ref, diag_.v_WCom_ref, diag_.a_WCom_ref);
      break;
    case Phase::kUnloadSwing:
      if (reactive_) {
        lip_com_reference(stance_cop_nearest_icp(false));
        break;
      }
      diag_.p_WCom_ref = com_over_stance_foot();
      diag_.v_WCom_ref.setZero();
      diag_.a_WCom_ref.setZero();
      break;
    case Phase::kStep:
      step_com_reference(t);
      break;
    case Phase::kTouchdown:
      touchdown_com_reference(t);
      break;
    default:
      diag_.p_WCom_ref = com_over_stance_foot();
      diag_.v_WCom_ref.setZero();
      diag_.a_WCom_ref.setZero();
      break;
  }
}

// The swing's CoM reference, and its target, swing sample and leg posture.
void Controller::step_com_reference(double t) noexcept {
  const EstimatedState& est = estimator_.state();
  // The CoM falls toward the step as a LIP about the stance CoP nearest the ICP: the
  // horizontal force then points from that CoP through the CoM, the wrench the foot can
  // give without a moment about the CoM. A zero horizontal force (the CoM as its own
  // reference) would need a CoP outside the foot; the QP's compromise rolls the robot.
  update_step_target(t);
  const model::Se3& X_WS = model::frame_pose(data_, model::sole_frame(stance_));
  if (config_.step.posture_from_ik) {
    // The legs' posture for the stance sole and the swing reference with the pelvis upright.
    const model::Se3 X_WRoot{base_orientation_ref_, est.q.head<3>()};
    std::array<model::Se3, 2> X_WSole;
    X_WSole[static_cast<int>(stance_)] = X_WS;
    X_WSole[swing()] = model::Se3{flat(X_WS.R), step_swing_.sample().p};
    diag_.leg_ik = leg_ik_.solve_legs(X_WRoot, X_WSole[kLeft], X_WSole[kRight], q_posture_ref_,
                                      q_posture_ref_);
  }
  lip_com_reference(stance_cop_nearest_icp(config_.step.steer_icp_to_swing_side &&
                                           placement_.target.crossing_active));
}

// The stance CoP nearest the ICP, cop_margin_m inside the QP's present rectangle; steer: on the
// stance sole's outer edge, away from the swing foot.
Eigen::Vector2d Controller::stance_cop_nearest_icp(bool steer) const noexcept {
  const model::FootRectangle r =
      model::for_foot(wrench_problem_.parameters().cop_rectangle, stance_);
  const double m = config_.step.cop_margin_m;
  const PlanarPose stance = planar_pose_of(model::frame_pose(data_, model::sole_frame(stance_)));
  const Eigen::Vector2d icp_S = stance.to_sole(estimator_.state().icp_W);
  const double outer_y = stance_ == model::Foot::kLeft ? r.y_max - m : r.y_min + m;
  return stance.to_world({std::clamp(icp_S.x(), r.x_min + m, r.x_max - m),
                          steer ? outer_y : std::clamp(icp_S.y(), r.y_min + m, r.y_max - m)});
}

// The CoM falls as a LIP about cop_W from its own state: the horizontal force points from that
// CoP through the CoM, a wrench the feet give without a moment about the CoM.
void Controller::lip_com_reference(const Eigen::Vector2d& cop_W) noexcept {
  const EstimatedState& est = estimator_.state();
  diag_.p_WCom_ref.head<2>() = est.p_WCom.head<2>();
  diag_.v_WCom_ref.head<2>() = est.v_WCom.head<2>();
  diag_.v_WCom_ref.z() = 0.0;
  diag_.a_WCom_ref.setZero();
  diag_.a_WCom_ref.head<2>() = est.omega0 * est.omega0 * (est.p_WCom.head<2>() - cop_W);
}

// After touchdown: the LIP about the touchdown's ICP for touchdown_capture_s, then the
// recentring (the min-jerk filter or the quintic to rest).
void Controller::touchdown_com_reference(double t) noexcept {
  const EstimatedState& est = estimator_.state();
  Eigen::Vector2d p, v, a;
  const double t_capture = config_.step.touchdown_capture_s;
  if (t < t_capture) {
    // The LIP with its CoP at the touchdown's ICP, from the CoM's state at touchdown.
    const double w = est.omega0;
    const Eigen::Vector2d d = (recentre_p0_ - capture_W_) * std::exp(-w * t);
    diag_.p_WCom_ref << capture_W_ + d, com_shift_.to.z();
    diag_.v_WCom_ref << -w * d, 0.0;
    diag_.a_WCom_ref << w * w * d, 0.0;
    return;
  }
  if (t_capture > 0.0 && !recentre_started_) {
    // The recentring from the reference's state.
    recentre_started_ = true;
    recentre_p0_ = diag_.p_WCom_ref.head<2>();
    recentre_v0_ = diag_.v_WCom_ref.head<2>();
    com_shift_.duration_s = config_.step.recentre_duration_s - t_capture;
    com_filter_.reset(recentre_p0_, recentre_v0_, diag_.a_WCom_ref.head<2>());
  }
  t -= t_capture;
  if (config_.step.com_from_ik_filter) {
    const MinJerkFilterOutput<Eigen::Vector2d>& f = com_filter_.step(com_filter_target_);
    p = f.p;
    v = f.v;
    a = f.a;
  } else {
    quintic_to_rest(recentre_p0_, recentre_v0_, Eigen::Vector2d::Zero(), com_shift_.to.head<2>(),
                    com_shift_.duration_s, t, p, v, a);
  }
  diag_.p_WCom_ref << p, com_shift_.to.z();
  diag_.v_WCom_ref << v, 0.0;
  diag_.a_WCom_ref << a, 0.0;
}

namespace {

// The soles' Jacobians, Jdot v, poses and velocities (world).
struct SoleKinematics {
  SoleJacobians J;
  SoleVector Jdot_v;
  std::array<model::Se3, 2> X_WSole;
  std::array<model::Vec6, 2> v_Sole;
};

// At the state data holds.
void sole_kinematics(const model::Model& model, const model::Data& data,
                     SoleKinematics& k) noexcept {
  model::FrameJacobian J_sole;
  for (int i = 0; i < 2; ++i) {
    const model::Frame frame = model::sole_frame(static_cast<model::Foot>(i));
    model::frame_jacobian(model, data, frame, J_sole);
    k.J.middleRows<6>(6 * i) = J_sole;
    k.Jdot_v.segment<6>(6 * i) = model::frame_jdot_v(model, data, frame);
    k.X_WSole[i] = model::frame_pose(data, frame);
    k.v_Sole[i] = model::frame_velocity(model, data, frame);
  }
}

}  // namespace

// Desired momentum rate (gravity included: it is the total rate the wrenches must produce), into
// diag_.hdot_desired_W. The integrals take the scaled errors: no wind-up while the gains ramp up.
void Controller::desired_momentum_rate(double mass, double t) noexcept {
  const EstimatedState& est = estimator_.state();
  const double dt = config_.period_s;
  const double gs = gain_scale_;
  const MomentumGains mg = scaled(config_.momentum, gs);
  const double com_kd = est.base_from_feet ? mg.com_kd_without_imu_1ps : mg.com_kd_1ps;
  const model::Vec3 com_error = diag_.p_WCom_ref - est.p_WCom;
  com_error_integral_ += gs * com_error * dt;
  diag_.hdot_desired_W.head<3>() =
      mass * (diag_.a_WCom_ref + com_kd * (diag_.v_WCom_ref - est.v_WCom) +
              mg.com_kp_1ps2 * com_error + mg.com_ki_1ps3 * com_error_integral_);
  const model::Vec3 h_ang = data_.h_G.tail<3>();
  h_ang_integral_ += gs * h_ang * dt;
  const model::Mat3 R_WB =
      Eigen::Quaterniond(est.q[6], est.q[3], est.q[4], est.q[5]).toRotationMatrix();
  double k_orientation = mg.base_orientation_kp_Nmprad;
  if (command_.phase == Phase::kStartup || command_.phase == Phase::kTwoFeetBalance) {
    k_orientation = mg.base_orientation_kp_two_feet_Nmprad;
  } else if (command_.phase == Phase::kShiftCom) {
    const double s = min_jerk(t, reactive_ ? config_.step.two_feet.max_shift_s
                                           : config_.sequence.shift_duration_s)
                         .s;
    k_orientation = (1.0 - s) * mg.base_orientation_kp_two_feet_Nmprad + s * k_orientation;
  }
  diag_.hdot_desired_W.tail<3>() = -mg.angular_kd_1ps * h_ang -
                                   mg.angular_ki_1ps2 * h_ang_integral_ +
                                   k_orientation * rotation_error(base_orientation_ref_, R_WB);
}

// The contacts of this phase (diag_.contacts); true while the swing foot is off the ground.
bool Controller::phase_contacts(double mass, double t,
                                const std::array<model::Se3, 2>& X_WSole) noexcept {
  std::array<FootContact, 2>& feet = diag_.contacts;
  for (int i = 0; i < 2; ++i) {
    feet[i] = sole_contact(X_WSole[i], config_.contact.min_normal_force_N);
  }
  const bool swinging = command_.phase == Phase::kLiftSwing ||
                        command_.phase == Phase::kOneFootBalance || command_.phase == Phase::kStep;
  FootContact& swing_foot = feet[static_cast<std::size_t>(swing())];
  if (command_.phase == Phase::kUnloadSwing) {
    const MinJerkProfile s = min_jerk(
        t, reactive_ ? config_.step.two_feet.unload_s : config_.sequence.unload_duration_s);
    swing_foot.f_max_N = unload_start_force_N_ * (1.0 - s.s);
    swing_foot.f_min_N = std::min(config_.contact.min_normal_force_N, swing_foot.f_max_N);
  }
  if (command_.phase == Phase::kTouchdown) {
    // The landed foot takes load progressively: its normal-force bound ramps from zero.
    const double s = load_from_ + (1.0 - load_from_) * min_jerk(t, config_.step.load_duration_s).s;
    if (s < 1.0) {
      swing_foot.f_max_N = s * mass * -model_.gravity_W.z();
      swing_foot.f_min_N = std::min(config_.contact.min_normal_force_N, swing_foot.f_max_N);
    }
  }
  if (swinging) swing_foot.active = false;
  return swinging;
}

// Sole wrenches (world axes, about the sole origins) from the QP's, into f_W (zero for a foot
// off the ground), and the QP's CoPs.
void Controller::sole_wrenches(const ContactWrenchSolution& sol, SoleVector& f_W) noexcept {
  const std::array<FootContact, 2>& feet = diag_.contacts;
  const double h_sole = model::kSoleAboveContactPlane_m;
  double fz_sum = 0.0;
  diag_.cop_qp_global_W.setZero();
  for (int i = 0; i < 2; ++i) {
    if (!feet[i].active) continue;
    const model::Mat3& R = feet[i].R_WC;
    const model::Vec3 force_W = R * sol.w_C[i].head<3>();
    const model::Vec3 r_W = R * model::Vec3(0.0, 0.0, -h_sole);
    f_W.segment<3>(6 * i) = force_W;
    f_W.segment<3>(6 * i + 3) = R * sol.w_C[i].tail<3>() + r_W.cross(force_W);
    diag_.cop_qp_W[i] = feet[i].p_WC + R * model::Vec3(sol.cop_C[i].x(), sol.cop_C[i].y(), 0.0);
    diag_.cop_qp_global_W += sol.w_C[i](2) * diag_.cop_qp_W[i];
    fz_sum += sol.w_C[i](2);
  }
  if (fz_sum > 0.0) diag_.cop_qp_global_W /= fz_sum;
}

// Sole accelerations into a_des (zero on entry): in contact, zero plus a damping of the sole's
// estimated motion (the constraint alone has no feedback, and a lightly loaded foot rolls on an
// edge when the torques miss); the swing task for a lifted swing sole.
void Controller::sole_accelerations(double t, const std::array<model::Se3, 2>& X_WSole,
                                    const std::array<model::Vec6, 2>& v_Sole, bool swinging,
                                    SoleVector& a_des) noexcept {
  const std::array<FootContact, 2>& feet = diag_.contacts;
  const double gs = gain_scale_;
  for (int i = 0; i < 2; ++i) {
    if (!feet[i].active) continue;
    const ContactFeedbackGains& cg = config_.contact_feedback;
    a_des.segment<6>(6 * i) = -(gs * cg.kd_1ps) * v_Sole[i];
    a_des.segment<3>(6 * i + 3) +=
        (gs * cg.kp_1ps2) * rotation_error(contact_orientation_ref_[i], X_WSole[i].R);
  }
  if (!swinging) return;
  model::Vec3 p_ref, v_ref, a_ref;
  model::Mat3 R_ref;
  if (command_.phase == Phase::kStep) {
    // The step: the swing reference, the sole flat and parallel to the stance foot.
    const SwingSample& sw = step_swing_.sample();
    p_ref = sw.p;
    v_ref = sw.v;
    a_ref = sw.a;
    R_ref = flat(X_WSole[static_cast<std::size_t>(stance_)].R);
  } else {
    const MinJerkProfile s = command_.phase == Phase::kLiftSwing
                                 ? min_jerk(t, config_.sequence.lift_duration_s)
                                 : MinJerkProfile{1.0, 0.0, 0.0};
    const model::Vec3 lift(0.0, 0.0, config_.sequence.lift_height_m);
    p_ref = swing_start_W_.p + s.s * lift;
    v_ref = s.ds * lift;
    a_ref = s.dds * lift;
    R_ref = swing_start_W_.R;
  }
  diag_.p_WSwing_ref = p_ref;
  const SwingGains& sg = config_.swing;
  const int sw = swing();
  const auto swi = static_cast<std::size_t>(sw);
  a_des.segment<3>(6 * sw) =
      a_ref + sg.kd_1ps * (v_ref - v_Sole[swi].head<3>()) + sg.kp_1ps2 * (p_ref - X_WSole[swi].p);
  a_des.segment<3>(6 * sw + 3) =
      sg.kp_1ps2 * rotation_error(R_ref, X_WSole[swi].R) - sg.kd_1ps * v_Sole[swi].tail<3>();
}

// The swinging leg's length handed to its knee near straight (KneeGuardConfig): the weight from
// the knee's flexion (smooth), in a step faded out over 40-60% of T; the knee's PD tracks the
// flexion reference, started from the knee's own state when the guard engages.
void Controller::knee_guard(double t, SoleRowToJoint& out) noexcept {
  const KneeGuardConfig& g = config_.knee_guard;
  out.weight = 0.0;
  const EstimatedState& est = estimator_.state();
  const model::Foot leg = model::other(stance_);
  const std::array<int, kLegJoints>& j = leg_ik_.leg_joints(leg);
  const int knee = j[3];
  const double flexion = -est.q[7 + knee], flexion_rate = -est.v[6 + knee];
  auto smoothstep = [](double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  };
  double w =
      1.0 - smoothstep((flexion - g.full_flexion_rad) / (g.free_flexion_rad - g.full_flexion_rad));
  if (command_.phase == Phase::kStep) {
    w *= 1.0 - smoothstep((t / step_swing_.step_time_s() - 0.4) / 0.2);
  }
  // The hip (the hip pitch body's origin) to the ankle (the ankle pitch body's).
  const model::Vec3 d = data_.X_WB[static_cast<std::size_t>(j[0] + 1)].p -
                        data_.X_WB[static_cast<std::size_t>(j[4] + 1)].p;
  const double length = d.norm();
  if (!g.enabled || !(w > 0.0) || !(length > 0.0)) {
    knee_guard_engaged_ = false;
    return;
  }
  using Scalar1 = Eigen::Matrix<double, 1, 1>;
  if (!knee_guard_engaged_) {
    knee_filter_.reset(Scalar1(flexion), Scalar1(flexion_rate));
    knee_guard_since_tick_ = tick_;
  }
  knee_guard_engaged_ = true;
  // Engaging ramps the weight in over kEngage_s: the row's switch would step the torques.
  constexpr double kEngage_s = 0.02;
  w *= smoothstep(static_cast<double>(tick_ - knee_guard_since_tick_ + 1) * config_.period_s /
                  kEngage_s);
  const MinJerkFilterOutput<Scalar1>& r = knee_filter_.step(Scalar1(g.free_flexion_rad));
  const double flexion_acceleration =
      r.a[0] + g.kd_1ps * (r.v[0] - flexion_rate) + g.kp_1ps2 * (r.p[0] - flexion);
  out.sole = static_cast<int>(leg);
  out.direction_W = d / length;
  out.joint = knee;
  out.weight = w;
  out.joint_acceleration_radps2 = -flexion_acceleration;  // iCub's knee bends negative
  out.sense = -1.0;  // flexion (q down) brings the sole toward the hip (+u)
}

bool Controller::balance() noexcept {
  const EstimatedState& est = estimator_.state();
  const double t = diag_.phase_time_s;

  // Kinematics at the estimate (the estimator ran forward_kinematics(q, v) and the centroidal
  // quantities on data_); Jacobians and Jdot v before crba/rnea reuse the workspace.
  SoleKinematics soles;
  sole_kinematics(model_, data_, soles);
  const auto& [J, Jdot_v, X_WSole, v_Sole] = soles;
  const double mass = data_.mass_kg;
  diag_.h_W = data_.h_G;
  const model::MassMatrix& M = model::crba(model_, data_, est.q);
  const model::VelocityVector& h = model::nonlinear_effects(model_, data_, est.q, est.v);

  desired_momentum_rate(mass, t);
  const bool swinging = phase_contacts(mass, t, X_WSole);

  mark(TickPhase::kDynamics);
  const ContactWrenchSolution& sol = wrench_problem_.solve(diag_.contacts, diag_.hdot_desired_W,
                                                           mass, model_.gravity_W, est.p_WCom);
  mark(TickPhase::kQp);
  diag_.wrenches = sol;
  diag_.hdot_qp_W = sol.hdot_W;
  if (sol.status != QpStatus::kOptimal) return false;

  SoleVector f_W = SoleVector::Zero();
  sole_wrenches(sol, f_W);
  SoleVector a_des = SoleVector::Zero();
  sole_accelerations(t, X_WSole, v_Sole, swinging, a_des);

  // Postural torques: gravity and contact compensation plus an inertia-scaled joint PD.
  const double gs = gain_scale_;
  const auto qj = est.q.tail<model::kNumJoints>();
  const auto vj = est.v.tail<model::kNumJoints>();
  const PosturalGains& pg = config_.postural;
  const model::JointVector qddot_posture =
      -(gs * pg.kp_1ps2) * (qj - q_posture_ref_) - (gs * pg.kd_1ps) * vj;
  constexpr int nj = model::kNumJoints;
  model::JointVector tau0 = h.tail<nj>();
  tau0.noalias() -= J.rightCols<nj>().transpose() * f_W;
  tau0.noalias() += M.bottomRightCorner<nj, nj>() * qddot_posture;
  diag_.tau_posture_Nm = tau0;
  model::JointVector tau;
  SoleRowToJoint to_joint;
  if (swinging) {
    knee_guard(t, to_joint);
  } else {
    knee_guard_engaged_ = false;
  }
  diag_.knee_guard_weight = to_joint.weight;
  if (!torques_.compute(M, h, J, Jdot_v, f_W, a_des, tau0, tau, &to_joint)) return false;
  // Viscous friction compensation on the legs only (see FrictionCompensation).
  tau.tail<12>() += (gs * config_.friction.viscous_fraction) *
                    model_.damping_Nmsprad.tail<12>().cwiseProduct(vj.tail<12>());
  diag_.tau_unsaturated_Nm = tau;
  command_.tau_Nm = tau;
  mark(TickPhase::kTorques);
  return true;
}

// The hold's damping takes the boards' own joint velocities where they are good: the
// estimator's filtered ones lag by joint_velocity_delay_s, too late for a stiff hold's damping
// on the light joints (docs/decisions.md).
void Controller::safe_stop_torques(const SensorState& sensors) noexcept {
  const EstimatedState& est = estimator_.state();
  model::JointVector v = est.v.tail<model::kNumJoints>();
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double vj = sensors.joint_velocity_radps[j];
    if (est.joint_bad_ticks[static_cast<std::size_t>(j)] == 0 && std::isfinite(vj)) v[j] = vj;
  }
  command_.tau_Nm = tau_hold_ff_ +
                    hold_kp_.cwiseProduct(q_hold_ - est.q.tail<model::kNumJoints>()) -
                    hold_kd_.cwiseProduct(v);
}

// The hold's feed-forward: the static torques of the posture at entry, at rest, with the
// contact wrenches the QP distributes over the feet the estimator has in contact (no momentum
// rate). The last torques would carry the swing's or the push's dynamics into the hold. Where
// the QP cannot balance the posture (the CoM beyond the support) the last good torques stay.
void Controller::hold_feedforward_at_entry() noexcept {
  const EstimatedState& est = estimator_.state();
  q_hold_ = est.q.tail<model::kNumJoints>();
  const model::VelocityVector v0 = model::VelocityVector::Zero();
  model::forward_kinematics(model_, data_, est.q, v0);
  model::center_of_mass(model_, data_);
  SoleKinematics soles;
  sole_kinematics(model_, data_, soles);
  const double mass = data_.mass_kg;
  const model::Vec3 p_WCom = data_.p_WCom;
  std::array<FootContact, 2>& feet = diag_.contacts;
  bool any = false;
  for (int i = 0; i < 2; ++i) {
    feet[i] = sole_contact(soles.X_WSole[i], config_.contact.min_normal_force_N);
    feet[i].active = est.feet[i].in_contact;
    any = any || feet[i].active;
  }
  const model::VelocityVector& g = model::nonlinear_effects(model_, data_, est.q, v0);
  tau_hold_ff_ = tau_last_good_;
  if (!any) return;
  const ContactWrenchSolution& sol =
      wrench_problem_.solve(feet, model::Vec6::Zero(), mass, model_.gravity_W, p_WCom);
  if (sol.status != QpStatus::kOptimal) return;
  SoleVector f_W = SoleVector::Zero();
  sole_wrenches(sol, f_W);
  constexpr int nj = model::kNumJoints;
  tau_hold_ff_ = g.tail<nj>();
  tau_hold_ff_.noalias() -= soles.J.rightCols<nj>().transpose() * f_W;
  saturate(tau_hold_ff_);
}

const Command& Controller::update(const SensorState& sensors) noexcept {
  mark(TickPhase::kBegin);
  estimator_.update(sensors, data_);
  mark(TickPhase::kEstimation);
  const EstimatedState& est = estimator_.state();
  const SafetyConfig& safety = config_.safety;
  command_.faults |= est.faults;
  // The gain ramp's scale for this tick: 0 on the first tick after activate(), 1 at the end.
  gain_scale_ = min_jerk(static_cast<double>(tick_), static_cast<double>(gain_ramp_ticks_)).s;

  if (!initialised_) {
    com_initial_W_ = est.p_WCom;
    diag_.p_WCom_ref = est.p_WCom;
    q_posture_ref_ = est.q.tail<model::kNumJoints>();
    q_hold_ = q_posture_ref_;
    base_orientation_ref_ =
        Eigen::Quaterniond(est.q[6], est.q[3], est.q[4], est.q[5]).toRotationMatrix();
    // Feet flat on the contact plane, with the heading they have.
    for (int i = 0; i < 2; ++i) {
      contact_orientation_ref_[i] =
          flat(model::frame_pose(data_, model::sole_frame(static_cast<model::Foot>(i))).R);
    }
    initialised_ = true;
    enter(Phase::kStartup);
  }

  // Inputs (docs/FAULTS.md): a joint or the IMU bad (invalid or stale) for at most
  // max_invalid_input_ticks consecutive ticks is ridden through on its last good value, one more
  // tick is the safe stop; an F/T bad degrades (the LIP placement, the kinematic touchdown) and
  // never stops.
  watch_lost_sources();
  // Safety checks that end in the safe stop.
  const Eigen::Quaterniond quat(est.q[6], est.q[3], est.q[4], est.q[5]);
  const double up = quat.toRotationMatrix()(2, 2);
  const bool fallen =
      est.com_height_m < safety.min_com_height_m || up < std::cos(safety.max_tilt_rad);
  if (fallen) command_.faults |= kFaultFall;
  if (command_.phase != Phase::kSafeStop &&
      (safe_stop_requested_ || fallen || invalid_input_ticks_ > safety.max_invalid_input_ticks)) {
    enter(Phase::kSafeStop);
  }

  update_references();
  mark(TickPhase::kStepping);

  if (command_.phase == Phase::kSafeStop) {
    safe_stop_torques(sensors);
  } else if (balance()) {
    diag_.consecutive_failures = 0;
    saturate(command_.tau_Nm);
    tau_last_good_ = command_.tau_Nm;
  } else {
    // Hold the last good torques for a bounded number of ticks, then stop safely.
    command_.faults |=
        diag_.wrenches.status != QpStatus::kOptimal ? kFaultQpInfeasible : kFaultTorqueSolve;
    command_.tau_Nm = tau_last_good_;
    if (++diag_.consecutive_failures > safety.max_failed_ticks) enter(Phase::kSafeStop);
  }
  saturate(command_.tau_Nm);
  ++tick_;
  mark(TickPhase::kEnd);
  return command_;
}

}  // namespace icub::control
