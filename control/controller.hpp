// The balancing and stepping controller: one tick (docs/design.md: estimation, momentum
// control with the contact-wrench QP, whole-body torques, the set-up state machine, the step on
// one foot when the ICP leaves the stance foot: trigger, capture-point target, swing, touchdown,
// recentring; safety). Either foot can be the stance foot (stance()): every piece is the same
// code, the side a runtime value.
//
// Lifecycle (ros2_control's words): the constructor configures (validates, may allocate);
// activate() starts from the first tick; update() runs every period and is noexcept, allocation-
// free and bounded; requests (one-foot balance, safe stop) are taken at the next update().
#pragma once

#include "control/command.hpp"
#include "control/contact_wrench_problem.hpp"
#include "control/controller_config.hpp"
#include "control/estimator.hpp"
#include "control/leg_ik.hpp"
#include "control/min_jerk.hpp"
#include "control/min_jerk_filter.hpp"
#include "control/sensor_state.hpp"
#include "control/step_plan.hpp"
#include "control/tick_phases.hpp"
#include "control/whole_body_torques.hpp"
#include "model/data.hpp"

namespace icub::control {

// Why a step has its step time (StepConfig::adaptive_step_time).
enum class StepTimeReason : std::uint8_t {
  kNominal,    // the nominal time's capture point lies inside the shrunk reachable set (or fixed)
  kShortened,  // the longest shorter time whose capture point lies inside it
  kShortest,   // none inside: the shortest time
  kPutDown,    // a source lost on one foot: the foot back down (SequenceConfig::put_down_s)
};
const char* step_time_reason_name(StepTimeReason reason) noexcept;

// What the tick computed, for logs and tests (world frame, SI).
struct ControllerDiagnostics {
  double phase_time_s = 0.0;
  model::Vec3 p_WCom_ref = model::Vec3::Zero();
  model::Vec3 v_WCom_ref = model::Vec3::Zero();
  model::Vec3 a_WCom_ref = model::Vec3::Zero();
  model::Vec6 h_W = model::Vec6::Zero();             // centroidal momentum (about the CoM)
  model::Vec6 hdot_desired_W = model::Vec6::Zero();  // PID law, gravity included
  model::Vec6 hdot_qp_W = model::Vec6::Zero();       // what the QP's wrenches give
  std::array<FootContact, 2> contacts{};
  ContactWrenchSolution wrenches;
  std::array<model::Vec3, 2> cop_qp_W{
      model::Vec3::Zero(),
      model::Vec3::Zero()};  // per foot, on the contact plane (valid when active)
  model::Vec3 cop_qp_global_W = model::Vec3::Zero();
  model::Vec3 p_WSwing_ref = model::Vec3::Zero();  // the swing sole's reference while it swings
  // Stepping: the trigger's geometry, the predicted capture point at touchdown and the target
  // (the swing sole origin), world xy, m.
  SupportGeometry support;
  Eigen::Vector2d trigger_icp_W = Eigen::Vector2d::Zero();  // what the trigger watches, world xy
  Eigen::Vector2d capture_point_at_touchdown_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d step_target_W = Eigen::Vector2d::Zero();
  bool step_clamped = false;
  double step_trigger_time_s = -1.0;  // the last step's trigger (from two feet: its shift's start)
  double touchdown_time_s = -1.0;     // the last step's touchdown
  int step_index = 0;                 // steps triggered since activate()
  double step_time_s = 0.0;           // the last step's T, s
  StepTimeReason step_time_reason = StepTimeReason::kNominal;
  model::Foot stance = model::Foot::kLeft;  // Controller::stance()
  // The last stepping decision (control/step_plan.hpp): worth stepping, the capture point's
  // excess outside the support at touchdown with the step and balancing alone, m; the ICP's
  // excess outside the support when it was made, m; the N-step check's steps to capture (0: not
  // capturable within kMaxPlanSteps, the step a best effort). plan_inputs: what it was made
  // from (capturable_distance_m() reports the bound from them).
  bool plan_step = false;
  double plan_excess_step_m = 0.0;
  double plan_excess_balance_m = 0.0;
  double plan_excess_now_m = 0.0;
  int plan_steps_to_capture = 0;
  StepPlanInputs plan_inputs;
  // The legs' IK for the postural references (StepConfig::posture_from_ik): the last solve's
  // statuses (swing: every tick of kStep; touchdown: the resting posture).
  LegsIkResult leg_ik;
  BaseForComResult rest_posture;
  model::JointVector tau_unsaturated_Nm = model::JointVector::Zero();
  model::JointVector tau_posture_Nm = model::JointVector::Zero();  // tau_0 of the torque problem
  // The swinging knee's share of its leg's length (KneeGuardConfig), 0..1.
  double knee_guard_weight = 0.0;
  int consecutive_failures = 0;
  // The worst leg or torso joint's consecutive bad (invalid or stale) ticks: the safe stop once
  // above SafetyConfig::max_invalid_input_ticks (an arm joint or the IMU lost is not a stop).
  int invalid_input_ticks = 0;
};

class Controller {
 public:
  // Validates config (std::invalid_argument naming the ControllerConfig or EstimatorConfig
  // field) and may allocate. model must outlive the controller.
  Controller(const model::Model& model, const ControllerConfig& config);

  // Starts over: phase kStartup, estimator reset, references taken from the first tick.
  void activate() noexcept;
  const Command& update(const SensorState& sensors) noexcept;

  // Two-feet balance -> CoM over the stance foot -> unload -> lift the other -> one-foot
  // balance. Taken once the gain ramp (ControllerConfig::gain_ramp_s) has ended, in two-feet
  // balance.
  void request_one_foot_balance(model::Foot stance = model::Foot::kLeft) noexcept {
    one_foot_requested_ = true;
    requested_stance_ = stance;
  }
  void request_safe_stop() noexcept { safe_stop_requested_ = true; }
  // In two-feet balance, the CoM reference is the initial CoM plus this offset (world, m, m/s,
  // m/s^2): for tracking tests and operators.
  void set_com_offset(const model::Vec3& p, const model::Vec3& v, const model::Vec3& a) noexcept;
  // Contact parameters from the next tick on (e.g. a lower friction coefficient). Not validated:
  // contradictory bounds make the QP infeasible, handled as a solver fault (held torques, then
  // the safe stop).
  void set_contact_parameters(const ContactParameters& params) noexcept {
    wrench_problem_.set_parameters(params);
  }

  // Stepping parameters (step time, placement model, limits, on/off) from the next trigger on;
  // configure time: validates (std::invalid_argument naming the field) and is refused (false,
  // nothing changed) while a step is under way (kStep, kTouchdown).
  [[nodiscard]] bool set_step_config(const StepConfig& step);

  // Told at each phase boundary of update() (control/tick_phases.hpp); nullptr: none. Must
  // outlive its use.
  void set_tick_observer(TickObserver* observer) noexcept { tick_observer_ = observer; }

  // The feedback gains' scale of the last update() (ControllerConfig::gain_ramp_s), in [0, 1]:
  // 0 on the first tick after activate() with a ramp (that command is the gravity compensation,
  // the host's first torque setpoints), 1 once the ramp is over and always without one. Before
  // the first update(): 0 with a ramp, 1 without.
  double gain_scale() const noexcept { return gain_scale_; }
  bool ramping() const noexcept { return gain_scale_ < 1.0; }
  Phase phase() const noexcept { return command_.phase; }
  // The foot the robot stands on in one-foot phases (kShiftCom to kTouchdown), the last one's
  // otherwise; the other one swings.
  model::Foot stance() const noexcept { return stance_; }
  const Command& command() const noexcept { return command_; }
  const EstimatedState& estimate() const noexcept { return estimator_.state(); }
  const ControllerDiagnostics& diagnostics() const noexcept { return diag_; }
  const ControllerConfig& config() const noexcept { return config_; }
  const model::Data& data() const noexcept { return data_; }
  // The safe stop's hold posture (rad, model::kJointNames order): the joints at its entry. The
  // host puts the boards in position mode there.
  const model::JointVector& hold_posture() const noexcept { return q_hold_; }
  // Its feed-forward (N m): the hold posture's static torques (gravity and the contact wrenches
  // distributed over the feet then in contact).
  const model::JointVector& hold_feedforward() const noexcept { return tau_hold_ff_; }
  // The hold's stiffness and damping per joint (SafetyConfig), N m/rad, N m s/rad.
  const model::JointVector& hold_stiffness() const noexcept { return hold_kp_; }

 private:
  void enter(Phase phase) noexcept;
  void update_references() noexcept;
  void advance_phase(double t) noexcept;
  void watch_step_trigger() noexcept;
  bool stance_trigger_fires() noexcept;
  void put_down() noexcept;
  bool put_down_needs_step(double t, double T) noexcept;
  void watch_support_trigger() noexcept;
  bool may_step() const noexcept;
  void trigger_icp() noexcept;
  void record_plan(const StepPlanInputs& in, const StepPlan& plan) noexcept;
  StepPlanInputs plan_inputs(const std::array<bool, 2>& on_ground) const noexcept;
  void start_reactive_step(const StepPlan& plan) noexcept;
  bool weight_shifted() const noexcept;
  void lip_com_reference(const Eigen::Vector2d& cop_W) noexcept;
  Eigen::Vector2d stance_cop_nearest_icp(bool steer) const noexcept;
  void watch_touchdown(double t) noexcept;
  void touch_down() noexcept;
  void update_com_reference(double t) noexcept;
  void step_com_reference(double t) noexcept;
  void touchdown_com_reference(double t) noexcept;
  void start_step() noexcept;
  void choose_step_time() noexcept;
  void shorten_step(double t) noexcept;
  StepLimits shrunk_limits() const noexcept;
  int longest_step_time_inside(CapturePointInputs in, double T_hi, double T_lo, int k_first,
                               double& T_s) const noexcept;
  CapturePointInputs capture_inputs(double elapsed_s, double step_time_s) const noexcept;
  void update_step_target(double t) noexcept;
  // X_WSole: the soles (left, right), the landed one lying flat where it is.
  void rest_posture(const std::array<model::Se3, 2>& X_WSole) noexcept;
  model::Vec3 com_over_stance_foot() const noexcept;
  int swing() const noexcept { return static_cast<int>(model::other(stance_)); }
  [[nodiscard]] bool balance() noexcept;
  void desired_momentum_rate(double mass, double t) noexcept;
  bool phase_contacts(double mass, double t, const std::array<model::Se3, 2>& X_WSole) noexcept;
  void sole_wrenches(const ContactWrenchSolution& sol, SoleVector& f_W) noexcept;
  void sole_accelerations(double t, const std::array<model::Se3, 2>& X_WSole,
                          const std::array<model::Vec6, 2>& v_Sole, bool swinging,
                          SoleVector& a_des) noexcept;
  void knee_guard(double t, SoleRowToJoint& out) noexcept;
  void safe_stop_torques(const SensorState& sensors) noexcept;
  void hold_feedforward_at_entry() noexcept;
  void return_to_two_feet() noexcept;
  void watch_lost_sources() noexcept;
  void saturate(model::JointVector& tau) const noexcept;
  void mark(TickPhase phase) noexcept {
    if (tick_observer_ != nullptr) tick_observer_->mark(phase);
  }

  const model::Model& model_;
  ControllerConfig config_;
  Estimator estimator_;
  ContactWrenchProblem wrench_problem_;
  WholeBodyTorques torques_;
  model::Data data_;
  Command command_;
  ControllerDiagnostics diag_;

  // State machine.
  long tick_ = 0;
  long gain_ramp_ticks_ = 0;  // ControllerConfig::gain_ramp_s in periods (0: no ramp)
  double gain_scale_ = 1.0;
  long phase_start_tick_ = 0;
  bool one_foot_requested_ = false;
  model::Foot requested_stance_ = model::Foot::kLeft;
  model::Foot stance_ = model::Foot::kLeft;
  bool safe_stop_requested_ = false;
  bool initialised_ = false;
  model::Vec3 com_initial_W_ = model::Vec3::Zero();
  model::Vec3 com_offset_p_ = model::Vec3::Zero(), com_offset_v_ = model::Vec3::Zero(),
              com_offset_a_ = model::Vec3::Zero();
  MinJerkSegment<model::Vec3> com_shift_;
  double unload_start_force_N_ = 0.0;
  model::Se3 swing_start_W_;
  StepTrigger trigger_;          // one foot: the ICP outside the stance foot's rectangle
  StepTrigger support_trigger_;  // two feet: outside the feet's support polygon
  // The step from two feet under way (kShiftCom, kUnloadSwing of a step, not the operator's
  // sequence) and its weight shift's CoP, world xy.
  bool reactive_ = false;
  bool put_down_ = false;  // this step is a put-down (put_down()) until it needs a step
  int put_down_outside_ticks_ = 0;
  Eigen::Vector2d shift_cop_W_ = Eigen::Vector2d::Zero();
  SwingTrajectory step_swing_;
  double step_time_ = 0.0;  // this step's T, s (choose_step_time)
  LegIk leg_ik_;
  MinJerkFilter<Eigen::Vector2d> com_filter_;
  // The knee guard's flexion reference (rad) and whether it is engaged (weight > 0 last tick).
  MinJerkFilter<Eigen::Matrix<double, 1, 1>> knee_filter_;
  bool knee_guard_engaged_ = false;
  long knee_guard_since_tick_ = 0;
  Eigen::Vector2d com_filter_target_ = Eigen::Vector2d::Zero();
  StepPlacement placement_;
  model::Vec3 step_target3_W_ = model::Vec3::Zero();
  Eigen::Vector2d recentre_p0_ = Eigen::Vector2d::Zero(), recentre_v0_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d capture_W_ = Eigen::Vector2d::Zero();  // the ICP at touchdown
  bool recentre_started_ = false;
  ContactParameters contact_before_step_;  // the QP's parameters, restored after kStep
  model::Mat3 base_orientation_ref_ = model::Mat3::Identity();
  std::array<model::Mat3, 2> contact_orientation_ref_{model::Mat3::Identity(),
                                                      model::Mat3::Identity()};
  model::JointVector q_posture_ref_ = model::JointVector::Zero();
  model::Vec3 com_error_integral_ = model::Vec3::Zero();
  model::Vec3 h_ang_integral_ = model::Vec3::Zero();

  // Safety.
  model::JointVector tau_last_good_ = model::JointVector::Zero();
  model::JointVector q_hold_ = model::JointVector::Zero();
  model::JointVector tau_hold_ff_ = model::JointVector::Zero();
  model::JointVector hold_kp_ = model::JointVector::Zero(), hold_kd_ = model::JointVector::Zero();
  int invalid_input_ticks_ = 0;
  bool two_feet_only_ = false;  // kDegradedTwoFeetOnly: sticky until activate()
  double load_from_ = 0.0;      // kTouchdown: the landed foot's load ramp starts at this fraction

  TickObserver* tick_observer_ = nullptr;
};

}  // namespace icub::control
