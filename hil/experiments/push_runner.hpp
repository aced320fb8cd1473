// The engine of the push experiments (hil/experiments/push_experiment.hpp): the set-up (two feet ->
// one foot -> the wait before the push; with stance two_feet, two feet until the push's time) and
// the push with its judgement, split so that a sweep runs the set-up once and copies the runner (a
// snapshot of the simulator, the sensors' noise state and the controller) for every trial.
// Configure time allocates; the ticks do not.
//
// Loop is the closed loop it runs: InProcessLoop (the controller on the simulator's readings,
// no CAN; the sweeps and most tests: PushRunner) or CanLoop (SIL mode 1: the same controller
// behind the RobotInterface, over the virtual buses to the virtual boards: CanPushRunner, which
// cannot be copied).
#pragma once

#include <array>
#include <iosfwd>
#include <memory>

#include "hil/experiments/csv_row.hpp"
#include "hil/experiments/push_bounds.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/recovery.hpp"
#include "hil/sil/can_loop.hpp"
#include "hil/sil/inprocess_loop.hpp"
#include "hil/sil/sim_truth.hpp"
#include "sim/standing.hpp"

namespace icub::hil {

// The judgement from the simulator's truth, shared by the runners here and the two-process plant
// (hil/sil/plant_process.cpp); noexcept, no heap. At the touchdown's tick: where the foot landed,
// the ICP's margin, the step; every tick (judge_tick): the first fall, the first non-finite state,
// the standing monitor (sim/standing.hpp), and once it is due (hil/experiments/recovery.hpp: the
// last touchdown or, without a step, the push's end, + e.settle_s) the judgement: recovered().
void record_touchdown(const Truth& truth, model::Foot stance, double t_s, PushResult& r) noexcept;
// The strategy's bound: J1 where a first step gains, else J0 (no step is taken there).
double strategy_bound(const PushBounds& b) noexcept;
// A step's record (PushResult::steps): at its trigger, the plan from the controller's
// diagnostics; at its touchdown, where the swing foot landed (t_s: the simulator's time).
void record_step_trigger(const control::Controller& controller, double t_s, PushResult& r) noexcept;
void record_step_touchdown(const Truth& truth, const control::Controller& controller, double t_s,
                           PushResult& r) noexcept;
void record_fall(const sim::Simulator& sim, const Truth& truth, const PushExperiment& e, double t_s,
                 PushResult& r) noexcept;
// step_under_way: a step triggered and not landed (the judgement waits for its touchdown).
void judge_tick(const sim::Simulator& sim, const Truth& truth, const PushExperiment& e, double t_s,
                double period_s, bool step_under_way, sim::StandingMonitor& standing,
                PushResult& r) noexcept;
// The evidence recovered() judges, from a result.
RecoveryEvidence recovery_evidence(const PushResult& r, bool step_under_way) noexcept;
// The standing monitor's configuration for an experiment (its fall thresholds).
sim::StandingConfig standing_config(const PushExperiment& e) noexcept;

// Over CAN (CanLoop): the log and the fault decorators (hil/sil/can_loop.hpp); ignored in process.
struct PushLoopOptions {
  std::size_t candump_capacity = 0;
  bool fault_ports = false;
  std::uint64_t fault_seed = 1;
  // The crane start-up (hil/runtime/controller_node.hpp) instead of starting on the ground, with
  // the experiment's gain ramp, or this one when the experiment has none; the experiment's times
  // (one_foot_at_s, max_duration_s) then count from the ramp's end.
  bool crane_startup = false;
  double crane_gain_ramp_s = 2.0;
};

// One row of the push experiment's CSV (NaN where a value does not apply in the phase).
struct PushCsvRecord {
  double time_s = 0.0;
  double phase = 0.0;                                 // control::Phase's value
  double faults = 0.0;                                // the command's FaultBit mask
  model::Vec3 com = model::Vec3::Zero();              // true CoM, world, m
  model::Vec3 com_ref = model::Vec3::Zero();          // the controller's CoM reference
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();      // true ICP, world xy
  Eigen::Vector2d icp_est = Eigen::Vector2d::Zero();  // the estimator's
  Eigen::Vector2d cop_est = Eigen::Vector2d::Zero();
  Eigen::Vector2d cp_pred = Eigen::Vector2d::Zero();  // predicted capture point (the swing)
  Eigen::Vector2d target = Eigen::Vector2d::Zero();   // the step target (step, touchdown)
  Eigen::Vector2d l_sole = Eigen::Vector2d::Zero();
  model::Vec3 r_sole = model::Vec3::Zero();
  model::Vec3 swing_ref = model::Vec3::Zero();  // the swing sole's reference (the swing)
  // The feet's box extents on the ground, world, m: x_min, x_max, y_min, y_max.
  std::array<double, 4> l_foot{}, r_foot{};
  double l_fz_N = 0.0, r_fz_N = 0.0;  // contact normal forces, true
  double push_fx_N = 0.0, push_fy_N = 0.0;
  double max_abs_tau_Nm = 0.0;  // the command's largest |torque|
  double stance = 0.0;          // the controller's stance foot: 0 left, 1 right
  double step_index = 0.0;      // steps triggered so far (the step under way: this one)
  double l_sole_z = 0.0;        // the left sole's height (appended: the columns before keep)
};

template <class V>
void visit_columns(V& v, const PushCsvRecord& r) {
  v.column("time_s", r.time_s);
  v.column("phase", r.phase);
  v.column("faults", r.faults);
  v.axes("com_", "xyz", "_m", r.com);
  v.axes("com_ref_", "xyz", "_m", r.com_ref);
  v.axes("icp_", "xy", "_m", r.icp);
  v.axes("icp_est_", "xy", "_m", r.icp_est);
  v.axes("cop_est_", "xy", "_m", r.cop_est);
  v.axes("cp_pred_", "xy", "_m", r.cp_pred);
  v.axes("target_", "xy", "_m", r.target);
  v.axes("l_sole_", "xy", "_m", r.l_sole);
  v.axes("r_sole_", "xyz", "_m", r.r_sole);
  v.axes("swing_ref_", "xyz", "_m", r.swing_ref);
  v.column("l_foot_x_min_m", r.l_foot[0]);
  v.column("l_foot_x_max_m", r.l_foot[1]);
  v.column("l_foot_y_min_m", r.l_foot[2]);
  v.column("l_foot_y_max_m", r.l_foot[3]);
  v.column("r_foot_x_min_m", r.r_foot[0]);
  v.column("r_foot_x_max_m", r.r_foot[1]);
  v.column("r_foot_y_min_m", r.r_foot[2]);
  v.column("r_foot_y_max_m", r.r_foot[3]);
  v.column("l_fz_N", r.l_fz_N);
  v.column("r_fz_N", r.r_fz_N);
  v.column("push_fx_N", r.push_fx_N);
  v.column("push_fy_N", r.push_fy_N);
  v.column("max_abs_tau_Nm", r.max_abs_tau_Nm);
  v.column("stance", r.stance);
  v.column("step_index", r.step_index);
  v.column("l_sole_z_m", r.l_sole_z);
}

template <class Loop>
class BasicPushRunner {
 public:
  explicit BasicPushRunner(const PushExperiment& e, const PushLoopOptions& options = {});
  BasicPushRunner(const BasicPushRunner&) =
      default;  // a snapshot: the copy runs on from the same state

  // Runs until push 1 (e.pushes[0]) is due (true: one-foot balance has lasted its
  // after_one_foot_s, or its time or event came), applying the other pushes that come first, or
  // until the set-up failed (false: fall, safe stop, judged, diverged or max_duration_s;
  // run_push() then reports it without push 1).
  [[nodiscard]] bool run_setup(std::ostream* csv, std::ostream* progress);

  // Changes the stepping parameters before run_push() (sweeps): on/off, placement model, T.
  // Throws std::logic_error during a step (the controller refuses the change).
  void set_stepping(bool enabled, control::PlacementModel model, double step_time_s);

  // Applies push 1 now (impulse, N s, over its duration_s, world xy direction, normalised here)
  // and runs, applying the other pushes as they come due, until the result is judged, the robot
  // has fallen or stopped safely (plus 0.5 s for the log), its state diverged, or
  // max_duration_s; a pushes list's push not applied by then is a kRecoveryPushMissed failure.
  PushResult run_push(double impulse_Ns, std::array<double, 2> direction_xy, std::ostream* csv,
                      std::ostream* progress);
  // After run_push(): runs on until t_end_s (max_duration_s does not apply), 0.5 s after a fall,
  // or a divergence; the push's judgement and the standing monitor go on (the fault matrix).
  void run_on(double t_end_s, std::ostream* csv, std::ostream* progress);
  const PushResult& result() const noexcept { return r_; }
  const sim::StandingMonitor& standing() const noexcept { return standing_; }

  // The experiment's own impulse for push 1: j0_fraction x J0 toward its direction, or
  // impulse_Ns.
  double default_impulse_Ns() const noexcept { return impulse_Ns(0); }
  // The bounds toward a direction (hil/experiments/push_bounds.hpp) with the current step
  // configuration, from the support at the snapshot (on two feet from the CoM at the start).
  PushBounds bounds(std::array<double, 2> direction_xy) const noexcept;
  // The step time chosen per step (StepConfig::adaptive_step_time) on or off, before run_push();
  // throws std::logic_error during a step.
  void set_adaptive_step_time(bool on);

  void write_csv_header(std::ostream& csv) const;
  const Loop& loop() const noexcept { return loop_; }
  Loop& loop() noexcept { return loop_; }

 private:
  void tick(std::ostream* csv, std::ostream* progress) noexcept;
  void write_csv_row(std::ostream& csv, const control::Command& cmd) noexcept;
  double time_s() const noexcept { return loop_.sim().state().time_s; }
  double impulse_Ns(int push) const noexcept;
  // The bounds toward d for the support now (the feet carrying more than 1% of the weight, bit 0
  // the left, 1 the right, into feet; on two feet about the CoM now); zero without a foot.
  PushBounds support_bounds(std::array<double, 2> d, std::uint8_t& feet) const noexcept;
  // The one-foot request when its time has come.
  void request_one_foot() noexcept;
  // Push i's start has come (its event happened, delay_s ago).
  bool due(int push) const noexcept;
  // Applies every due push but `skip` (not after a fall or a safe stop).
  void apply_due_pushes(int skip) noexcept;
  void apply_push(int push, double impulse_Ns, std::array<double, 2> direction_xy) noexcept;
  // A push under way, or one whose start is known or follows one-foot balance (no judgement).
  bool push_under_way() const noexcept;
  // An event: each push waiting for it learns its time.
  void event(PushTiming timing, int count, double t_s) noexcept;

  PushExperiment e_;
  Loop loop_;
  Truth truth_;
  double omega0_start_ = 0.0;
  double com_height_start_m_ = 0.0;
  Eigen::Vector2d com_start_W_ = Eigen::Vector2d::Zero();  // two feet: the CoM target
  PushResult r_;
  sim::StandingMonitor standing_;
  control::Phase last_phase_ = control::Phase::kStartup;
  double one_foot_requested_s_ = -1.0;
  int triggers_ = 0;  // seen as changes of the controller's step_trigger_time_s
  int touchdowns_ = 0;
  double trigger_time_s_ = -1.0;  // the controller's diagnostics, last seen
  double touchdown_time_s_ = -1.0;
  double next_progress_s_ = 1.0;
  PushCsvRecord record_;
  CsvRow row_{10};  // reserved once: filling it does not allocate
};

using PushRunner = BasicPushRunner<InProcessLoop>;
using CanPushRunner = BasicPushRunner<CanLoop>;
extern template class BasicPushRunner<InProcessLoop>;
extern template class BasicPushRunner<CanLoop>;

}  // namespace icub::hil
