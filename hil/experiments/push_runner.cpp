#include "hil/experiments/push_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "hil/experiments/csv_row.hpp"
#include "hil/experiments/run_files.hpp"
#include "sim/model_mismatch.hpp"

namespace icub::hil {
namespace {

using control::Phase;

constexpr double kAfterFall_s = 0.5;  // the log goes on this long after a fall
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

InProcessLoopConfig loop_config(const PushExperiment& e) {
  InProcessLoopConfig c;
  c.sim = e.scenario.sim;
  c.sensors = e.scenario.sensors;
  c.controller = experiment_controller_config(e);  // sim.period_s is its period (the reader)
  return c;
}

Eigen::Vector2d xy(const model::Se3& X) noexcept { return X.p.head<2>(); }

void box_extent(const Truth& t, model::Foot foot, double& x_min, double& x_max, double& y_min,
                double& y_max) noexcept {
  Eigen::Vector2d c[4];
  foot_corners_xy(t, foot, c);
  x_min = x_max = c[0].x();
  y_min = y_max = c[0].y();
  for (const Eigen::Vector2d& p : c) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
}

template <class Loop>
auto config_for(const PushExperiment& e, const PushLoopOptions& o);
template <>
auto config_for<InProcessLoop>(const PushExperiment& e, const PushLoopOptions&) {
  return loop_config(e);
}
template <>
auto config_for<CanLoop>(const PushExperiment& e, const PushLoopOptions& o) {
  if (e.rate_hz != 1000) {
    throw std::invalid_argument(
        "push experiment over CAN: the topology's rates are for a 1000 Hz "
        "controller, the experiment asks for " +
        std::to_string(e.rate_hz) + " Hz (run it in process instead)");
  }
  CanLoopConfig c;
  c.loop = loop_config(e);
  c.candump_capacity = o.candump_capacity;
  c.fault_ports = o.fault_ports;
  c.fault_seed = o.fault_seed;
  if (o.crane_startup) {
    c.node.crane.enabled = true;
    if (!(c.loop.controller.gain_ramp_s > 0.0)) c.loop.controller.gain_ramp_s = o.crane_gain_ramp_s;
  }
  return c;
}

}  // namespace

void record_touchdown(const Truth& truth, model::Foot stance, double t_s, PushResult& r) noexcept {
  const model::Se3& X_WS = model::frame_pose(truth.data, model::sole_frame(stance));
  const model::Se3& X_WSw = model::frame_pose(truth.data, model::sole_frame(model::other(stance)));
  r.touched_down = true;
  r.touchdown_s = t_s;
  r.last_touchdown_s = t_s;
  r.landed_W = xy(X_WSw);
  r.icp_at_touchdown_W = truth.icp;
  r.icp_margin_at_touchdown_m = icp_margin_two_feet(truth);
  r.step_length_m = (r.landed_W - xy(X_WS)).norm();
  r.step_travel_m = (r.landed_W - r.swing_start_W).norm();
  r.landing_error_m = (r.landed_W - r.final_target_W).norm();
}

double strategy_bound(const PushBounds& b) noexcept { return b.steps ? b.j1_Ns : b.j0_Ns; }

void record_step_trigger(const control::Controller& c, double t_s, PushResult& r) noexcept {
  const control::ControllerDiagnostics& d = c.diagnostics();
  ++r.num_steps;
  if (r.num_steps > kMaxRecordedSteps) return;
  StepRecord& step = r.steps[static_cast<std::size_t>(r.num_steps - 1)];
  step.trigger_s = t_s;
  step.stance = c.stance();
  step.icp_excess_m = d.plan_excess_now_m;
  step.steps_to_capture = d.plan_steps_to_capture;
  // The bound along the ICP's direction from the support's nearest point.
  const control::StepPlanInputs& in = d.plan_inputs;
  const control::SupportPolygon support =
      control::support_polygon(in.rectangle_left_sole, in.soles, in.on_ground);
  Eigen::Vector2d near_W = in.icp_W;
  const double out = control::outside_distance(support, in.icp_W, &near_W);
  step.capturable_m = out > 0.0 ? control::capturable_distance_m(
                                      in, near_W, (in.icp_W - near_W) / out, control::kMaxPlanSteps)
                                : kNaN;
}

void record_step_touchdown(const Truth& truth, const control::Controller& c, double t_s,
                           PushResult& r) noexcept {
  if (r.num_steps < 1 || r.num_steps > kMaxRecordedSteps) return;
  StepRecord& step = r.steps[static_cast<std::size_t>(r.num_steps - 1)];
  step.touchdown_s = t_s;
  step.landed_W = xy(model::frame_pose(truth.data, model::sole_frame(model::other(c.stance()))));
  step.landing_error_m = (step.landed_W - step.target_W).norm();
  step.icp_margin_m = icp_margin_two_feet(truth);
}

void record_fall(const sim::Simulator& sim, const Truth& truth, const PushExperiment& e, double t_s,
                 PushResult& r) noexcept {
  if (r.fall.fallen) return;
  const sim::FallStatus f = sim::detect_fall(sim.model(), truth.data, e.scenario.fall);
  if (f.fallen) {
    r.fall = f;
    r.fall_time_s = t_s;
  }
}

RecoveryEvidence recovery_evidence(const PushResult& r, bool step_under_way) noexcept {
  RecoveryEvidence e;
  e.push_applied = r.pushes_applied > 0;
  e.push_end_s = r.pushes_end_s;
  e.last_touchdown_s = r.last_touchdown_s;
  e.step_under_way = step_under_way;
  e.fall_s = r.fall.fallen ? r.fall_time_s : -1.0;
  e.safe_stop_s = r.safe_stop_s;
  e.diverged_s = r.diverged_s;
  e.judged_at_s = r.judged_at_s;
  e.standing = r.standing.standing;
  return e;
}

sim::StandingConfig standing_config(const PushExperiment& e) noexcept {
  sim::StandingConfig c;
  c.fall = e.scenario.fall;
  return c;
}

void judge_tick(const sim::Simulator& sim, const Truth& truth, const PushExperiment& e, double t_s,
                double period_s, bool step_under_way, sim::StandingMonitor& standing,
                PushResult& r) noexcept {
  record_fall(sim, truth, e, t_s, r);
  if (r.diverged_s < 0.0 && sim.divergence() != sim::Divergence::kNone) {
    r.diverged_s = sim.diverged_at_s();
    r.divergence = sim.divergence();
  }
  r.standing_end = standing.update(sim, truth.data);
  if (r.judged) return;  // the judgement is the push's: what comes later does not change it
  RecoveryEvidence ev = recovery_evidence(r, step_under_way);
  const double due = recovery_judgement_s(ev, e.settle_s);
  if (due < 0.0 || t_s + 0.5 * period_s < due) {
    r.recovery_failures = recovery_failures(ev, e.settle_s);  // so far, for the summary
    return;
  }
  r.judged = true;
  r.judged_at_s = t_s;
  r.standing = r.standing_end;
  r.settle_speed_mps = truth.data.v_WCom.head<2>().norm();
  r.base_tilt_deg = sim::detect_fall(sim.model(), truth.data, e.scenario.fall).tilt_deg;
  const Eigen::Vector2d com = truth.data.p_WCom.head<2>();
  r.com_margin_m = r.touched_down || e.two_feet ? margin_two_feet(truth, com)
                                                : margin_one_foot(truth, e.stance, com);
  ev.judged_at_s = t_s;
  ev.standing = r.standing.standing;
  r.recovery_failures = recovery_failures(ev, e.settle_s);
  r.recovered = r.recovery_failures == 0;
}

template <class Loop>
BasicPushRunner<Loop>::BasicPushRunner(const PushExperiment& e, const PushLoopOptions& o)
    : e_(e),
      loop_(config_for<Loop>(e, o), sim::perturbed_model(model::icub_model(), e.scenario.mismatch)),
      standing_(standing_config(e)) {
  double t0 = 0.0;  // the experiment's start (its at_s count from it)
  if constexpr (std::is_same_v<Loop, CanLoop>) {
    if (o.crane_startup) {  // the experiment starts when the gains are up
      t0 = time_s() + loop_.controller().config().gain_ramp_s;
      e_.one_foot_at_s += t0;
      e_.max_duration_s += t0;
    }
  }
  update_truth(loop_.sim(), truth_);
  omega0_start_ = truth_.omega0;
  com_height_start_m_ = truth_.data.p_WCom.z();
  com_start_W_ = truth_.data.p_WCom.head<2>();
  const control::ControllerDiagnostics& diag = loop_.controller().diagnostics();
  trigger_time_s_ = diag.step_trigger_time_s;
  touchdown_time_s_ = diag.touchdown_time_s;
  r_.num_pushes = static_cast<int>(std::min<std::size_t>(e_.pushes.size(), kMaxExperimentPushes));
  for (int i = 0; i < r_.num_pushes; ++i) {
    const ExperimentPush& p = e_.pushes[static_cast<std::size_t>(i)];
    AppliedPush& a = r_.pushes[static_cast<std::size_t>(i)];
    a.timing = p.timing;
    a.delay_s = p.delay_s;
    a.event = p.event;
    if (p.timing == PushTiming::kAt) a.event_s = t0;
  }
}

template <class Loop>
void BasicPushRunner<Loop>::set_stepping(bool enabled, control::PlacementModel model,
                                         double step_time_s) {
  control::StepConfig s = loop_.controller().config().step;
  s.enabled = enabled;
  s.model = model;
  s.swing.step_time_s = step_time_s;
  if (!loop_.controller().set_step_config(s)) {
    throw std::logic_error("set_stepping: refused while a step is under way (before run_push())");
  }
  e_.stepping = enabled;
  e_.placement_model = model;
  e_.step_time_s = step_time_s;
}

template <class Loop>
PushBounds BasicPushRunner<Loop>::bounds(std::array<double, 2> d) const noexcept {
  return push_bounds(loop_.controller().config(),
                     bounds_support(truth_, e_.two_feet, e_.stance, com_start_W_),
                     loop_.sim().model().total_mass_kg, omega0_start_, d);
}

template <class Loop>
void BasicPushRunner<Loop>::set_adaptive_step_time(bool on) {
  control::StepConfig s = loop_.controller().config().step;
  s.adaptive_step_time = on;
  if (!loop_.controller().set_step_config(s)) {
    throw std::logic_error(
        "set_adaptive_step_time: refused while a step is under way (before run_push())");
  }
}

template <class Loop>
double BasicPushRunner<Loop>::impulse_Ns(int push) const noexcept {
  const ExperimentPush& p = e_.pushes[static_cast<std::size_t>(push)];
  if (p.bound_fraction > 0.0) {
    std::uint8_t feet = 0;
    return p.bound_fraction * strategy_bound(support_bounds(p.direction_xy, feet));
  }
  if (p.j0_fraction > 0.0) return p.j0_fraction * bounds(p.direction_xy).j0_Ns;
  return p.impulse_Ns;
}

template <class Loop>
PushBounds BasicPushRunner<Loop>::support_bounds(std::array<double, 2> d,
                                                 std::uint8_t& feet) const noexcept {
  const sim::Simulator& sim = loop_.sim();
  const double weight_N = sim.model().total_mass_kg * -sim.model().gravity_W.z();
  double fz[2] = {0.0, 0.0};
  for (int k = 0; k < sim::kNumContacts; ++k) fz[k / 4] += sim.state().contacts[k].force_W.z();
  feet = static_cast<std::uint8_t>((fz[0] > 0.01 * weight_N ? 1 : 0) |
                                   (fz[1] > 0.01 * weight_N ? 2 : 0));
  if (feet == 0) return PushBounds{};
  const bool two_feet = feet == 3;
  const model::Foot stance = feet == 2 ? model::Foot::kRight : model::Foot::kLeft;
  return push_bounds(loop_.controller().config(),
                     bounds_support(truth_, two_feet, stance, truth_.data.p_WCom.head<2>()),
                     sim.model().total_mass_kg, truth_.omega0, d);
}

template <class Loop>
void BasicPushRunner<Loop>::request_one_foot() noexcept {
  const double period = loop_.controller().config().period_s;
  if (e_.two_feet) return;
  if (one_foot_requested_s_ < 0.0 && time_s() + 0.5 * period >= e_.one_foot_at_s) {
    loop_.controller().request_one_foot_balance(e_.stance);
    one_foot_requested_s_ = time_s();
  }
}

template <class Loop>
bool BasicPushRunner<Loop>::due(int push) const noexcept {
  const AppliedPush& a = r_.pushes[static_cast<std::size_t>(push)];
  const double period = loop_.controller().config().period_s;
  return a.start_s < 0.0 && a.event_s >= 0.0 && time_s() + 0.5 * period >= a.event_s + a.delay_s;
}

template <class Loop>
void BasicPushRunner<Loop>::apply_due_pushes(int skip) noexcept {
  if (r_.fall.fallen || r_.safe_stop_s >= 0.0) return;
  for (int i = 0; i < r_.num_pushes; ++i) {
    if (i == skip || !due(i)) continue;
    apply_push(i, impulse_Ns(i), e_.pushes[static_cast<std::size_t>(i)].direction_xy);
  }
}

template <class Loop>
void BasicPushRunner<Loop>::apply_push(int i, double impulse, std::array<double, 2> d) noexcept {
  const ExperimentPush& p = e_.pushes[static_cast<std::size_t>(i)];
  AppliedPush& a = r_.pushes[static_cast<std::size_t>(i)];
  const double t = time_s();
  a.start_s = t;
  a.impulse_Ns = impulse;
  a.direction_xy = d;
  if (i == 0) {
    r_.impulse_Ns = impulse;
    r_.push_start_s = t;
  }
  if (!(impulse > 0.0)) return;  // no push (a sweep's zero, a file's 0 J0)
  // Whole or not at all: a push the run's end would cut is not applied.
  if (t + p.duration_s > e_.max_duration_s + 1e-9) {
    a.too_late = true;
    return;
  }
  sim::Push push;
  push.body = p.body;
  push.p_BPoint = p.point_B_m;
  push.direction_W = model::Vec3(d[0], d[1], 0.0);
  push.duration_s = p.duration_s;
  push.force_N = impulse / p.duration_s;
  push.start_s = t;
  a.applied = loop_.sim().add_push(push);
  if (!a.applied) return;
  a.end_s = t + p.duration_s;
  ++r_.pushes_applied;
  r_.pushes_end_s = std::max(r_.pushes_end_s, a.end_s);
  if (i == 0) {
    r_.push_applied = true;
    r_.push_end_s = a.end_s;
  }
  // The support at the start: the feet carrying more than 1% of the weight, and its bounds.
  const PushBounds b = support_bounds(d, a.feet);
  a.support_j0_Ns = b.j0_Ns;
  a.support_j1_Ns = b.j1_Ns;
  a.strategy_bound_Ns = strategy_bound(b);
  a.icp_margin_m = a.feet == 3   ? icp_margin_two_feet(truth_)
                   : a.feet == 1 ? icp_margin_one_foot(truth_, model::Foot::kLeft)
                   : a.feet == 2 ? icp_margin_one_foot(truth_, model::Foot::kRight)
                                 : 0.0;
}

template <class Loop>
bool BasicPushRunner<Loop>::push_under_way() const noexcept {
  const double t = time_s();
  for (int i = 0; i < r_.num_pushes; ++i) {
    const AppliedPush& a = r_.pushes[static_cast<std::size_t>(i)];
    if (a.applied && t < a.end_s) return true;
    if (a.start_s >= 0.0) continue;  // over, or not applied
    if (a.event_s >= 0.0) return true;
    // One-foot balance is always requested: its pushes are awaited.
    if (a.timing == PushTiming::kAfterOneFoot && !r_.fall.fallen && r_.safe_stop_s < 0.0) {
      return true;
    }
  }
  return false;
}

template <class Loop>
void BasicPushRunner<Loop>::event(PushTiming timing, int count, double t_s) noexcept {
  for (int i = 0; i < r_.num_pushes; ++i) {
    AppliedPush& a = r_.pushes[static_cast<std::size_t>(i)];
    if (a.timing == timing && a.event_s < 0.0 &&
        (timing == PushTiming::kAfterOneFoot || a.event == count)) {
      a.event_s = t_s;
    }
  }
}

template <class Loop>
void BasicPushRunner<Loop>::write_csv_header(std::ostream& csv) const {
  csv << csv_header<PushCsvRecord>() << '\n';
}

// One row of the CSV: this tick's record (PushCsvRecord), from the truth and the controller.
template <class Loop>
void BasicPushRunner<Loop>::write_csv_row(std::ostream& csv, const control::Command& cmd) noexcept {
  const sim::Simulator& sim = loop_.sim();
  const double t = sim.state().time_s;
  const control::Controller& controller = loop_.controller();
  const control::ControllerDiagnostics& diag = controller.diagnostics();
  const model::Se3& X_WL = model::frame_pose(truth_.data, model::Frame::kLeftSole);
  const model::Se3& X_WR = model::frame_pose(truth_.data, model::Frame::kRightSole);
  const control::EstimatedState& est = controller.estimate();
  const bool stepping = cmd.phase == Phase::kStep || cmd.phase == Phase::kTouchdown;
  PushCsvRecord& rec = record_;
  rec.time_s = t;
  rec.phase = static_cast<double>(static_cast<int>(cmd.phase));
  rec.faults = static_cast<double>(cmd.faults);
  rec.com = truth_.data.p_WCom;
  rec.com_ref = diag.p_WCom_ref;
  rec.icp = truth_.icp;
  rec.icp_est = est.icp_W;
  rec.cop_est = est.cop_W.head<2>();
  const Eigen::Vector2d nan2(kNaN, kNaN);
  rec.cp_pred = cmd.phase == Phase::kStep ? diag.capture_point_at_touchdown_W : nan2;
  rec.target = stepping ? diag.step_target_W : nan2;
  rec.l_sole = xy(X_WL);
  rec.r_sole = X_WR.p;
  rec.swing_ref = cmd.phase == Phase::kStep ? diag.p_WSwing_ref : model::Vec3::Constant(kNaN);
  box_extent(truth_, model::Foot::kLeft, rec.l_foot[0], rec.l_foot[1], rec.l_foot[2],
             rec.l_foot[3]);
  box_extent(truth_, model::Foot::kRight, rec.r_foot[0], rec.r_foot[1], rec.r_foot[2],
             rec.r_foot[3]);
  double fz[2] = {0.0, 0.0};
  for (int k = 0; k < sim::kNumContacts; ++k) fz[k / 4] += sim.state().contacts[k].force_W.z();
  rec.l_fz_N = fz[0];
  rec.r_fz_N = fz[1];
  rec.push_fx_N = sim.state().push_force_W.x();
  rec.push_fy_N = sim.state().push_force_W.y();
  rec.max_abs_tau_Nm = cmd.tau_Nm.cwiseAbs().maxCoeff();
  rec.stance = static_cast<double>(static_cast<int>(controller.stance()));
  rec.step_index = static_cast<double>(diag.step_index);
  rec.l_sole_z = X_WL.p.z();
  CsvRow& row = row_;
  row.clear();
  visit_columns(row, rec);
  csv << row.text() << '\n';
  ++r_.rows;
}

template <class Loop>
void BasicPushRunner<Loop>::tick(std::ostream* csv, std::ostream* progress) noexcept {
  const control::Command& cmd = loop_.step();
  const sim::Simulator& sim = loop_.sim();
  const double t = sim.state().time_s;
  update_truth(sim, truth_);
  const control::Controller& controller = loop_.controller();
  const control::ControllerDiagnostics& diag = controller.diagnostics();
  r_.final_phase = cmd.phase;
  r_.faults = cmd.faults;
  r_.simulated_s = t;
  if (cmd.phase == Phase::kSafeStop && r_.safe_stop_s < 0.0) r_.safe_stop_s = t;
  if (cmd.phase == Phase::kOneFootBalance && r_.one_foot_reached_s < 0.0) {
    r_.one_foot_reached_s = t;
    event(PushTiming::kAfterOneFoot, 1, t);
  }
  // Triggers and touchdowns, counted as the controller stamps them (a step may follow a step).
  if (diag.step_trigger_time_s != trigger_time_s_) {
    trigger_time_s_ = diag.step_trigger_time_s;
    event(PushTiming::kAfterTrigger, ++triggers_, t);
    record_step_trigger(controller, t, r_);
  }
  if (diag.touchdown_time_s != touchdown_time_s_) {
    touchdown_time_s_ = diag.touchdown_time_s;
    event(PushTiming::kAfterTouchdown, ++touchdowns_, t);
    record_step_touchdown(truth_, controller, t, r_);
  }
  const model::Se3& X_WL = model::frame_pose(truth_.data, model::Frame::kLeftSole);
  const model::Se3& X_WR = model::frame_pose(truth_.data, model::Frame::kRightSole);

  // The step, as it happens.
  if (cmd.phase == Phase::kStep) {
    if (!r_.triggered) {
      r_.triggered = true;
      r_.trigger_s = t;
      r_.swing_start_W = xy(controller.stance() == model::Foot::kLeft ? X_WR : X_WL);
      r_.predicted_cp_at_trigger_W = diag.capture_point_at_touchdown_W;
    }
    r_.predicted_cp_last_W = diag.capture_point_at_touchdown_W;
    r_.final_target_W = diag.step_target_W;
    r_.target_clamped = diag.step_clamped;
    if (r_.num_steps > 0 && r_.num_steps <= kMaxRecordedSteps) {
      StepRecord& step = r_.steps[static_cast<std::size_t>(r_.num_steps - 1)];
      step.target_W = diag.step_target_W;
      step.step_time_s = diag.step_time_s;
    }
  }
  if (cmd.phase == Phase::kTouchdown && last_phase_ != Phase::kTouchdown) {
    if (!r_.touched_down) {
      record_touchdown(truth_, controller.stance(), t, r_);
    } else {
      r_.last_touchdown_s = t;  // a later step
    }
  }
  last_phase_ = cmd.phase;
  const bool step_under_way = cmd.phase == Phase::kStep || (r_.triggered && !r_.touched_down);
  judge_tick(sim, truth_, e_, t, controller.config().period_s, step_under_way || push_under_way(),
             standing_, r_);

  if (csv != nullptr) write_csv_row(*csv, cmd);

  if (progress != nullptr && t + 1e-9 >= next_progress_s_) {
    char line[256];
    std::snprintf(
        line, sizeof line,
        "[push-recovery] t %6.3f s  %-17s  CoM (%+.4f, %+.4f) m  ICP (%+.4f, %+.4f) m%s\n", t,
        control::phase_name(cmd.phase), truth_.data.p_WCom.x(), truth_.data.p_WCom.y(),
        truth_.icp.x(), truth_.icp.y(), r_.fall.fallen ? "  FALLEN" : "");
    *progress << line << std::flush;
    next_progress_s_ += 1.0;
  }
}

template <class Loop>
bool BasicPushRunner<Loop>::run_setup(std::ostream* csv, std::ostream* progress) {
  const double period = loop_.controller().config().period_s;
  while (time_s() + 0.5 * period < e_.max_duration_s) {
    request_one_foot();
    if (r_.fall.fallen || r_.safe_stop_s >= 0.0) return false;
    if (r_.judged || r_.diverged_s >= 0.0) return false;
    apply_due_pushes(0);
    if (due(0)) return true;
    tick(csv, progress);
  }
  return false;
}

template <class Loop>
PushResult BasicPushRunner<Loop>::run_push(double impulse_Ns, std::array<double, 2> d,
                                           std::ostream* csv, std::ostream* progress) {
  const double n = std::hypot(d[0], d[1]);
  d = {d[0] / n, d[1] / n};
  const PushBounds b = bounds(d);
  r_.r_max_m = b.r_max_m;
  r_.j0_Ns = b.j0_Ns;
  r_.j1_Ns = b.j1_Ns;
  r_.j2_Ns = b.j2_Ns;
  r_.omega0 = omega0_start_;
  r_.impulse_Ns = impulse_Ns;
  const double period = loop_.controller().config().period_s;
  const bool ready = due(0) && !r_.fall.fallen && r_.safe_stop_s < 0.0;
  if (ready) apply_push(0, impulse_Ns, d);
  // Runs while a push was applied or one may still come (push 1 alone with no impulse: none).
  auto pending = [this] {
    for (int i = 0; i < r_.num_pushes; ++i) {
      if (r_.pushes[static_cast<std::size_t>(i)].start_s < 0.0) return true;
    }
    return false;
  };
  const bool run = ready && (r_.pushes_applied > 0 || pending());
  while (run && time_s() + 0.5 * period < e_.max_duration_s) {
    if (r_.judged || r_.diverged_s >= 0.0) break;
    if (r_.fall.fallen && time_s() >= r_.fall_time_s + kAfterFall_s) break;
    // A step that ended in the safe stop is over: nothing more to judge.
    if (r_.safe_stop_s >= 0.0 && time_s() >= r_.safe_stop_s + kAfterFall_s) break;
    request_one_foot();
    apply_due_pushes(-1);
    tick(csv, progress);
  }
  // A pushes list's push that never came: never a recovery.
  if (e_.push_list) {
    for (int i = 0; i < r_.num_pushes; ++i) {
      const AppliedPush& a = r_.pushes[static_cast<std::size_t>(i)];
      if (!a.applied && (a.start_s < 0.0 || a.too_late)) {
        r_.recovery_failures |= kRecoveryPushMissed;
        r_.recovered = false;
      }
    }
  }
  if (csv != nullptr) csv->flush();
  return r_;
}

template <class Loop>
void BasicPushRunner<Loop>::run_on(double t_end_s, std::ostream* csv, std::ostream* progress) {
  const double period = loop_.controller().config().period_s;
  while (time_s() + 0.5 * period < t_end_s) {
    if (r_.diverged_s >= 0.0) break;
    if (r_.fall.fallen && time_s() >= r_.fall_time_s + kAfterFall_s) break;
    tick(csv, progress);
  }
  if (csv != nullptr) csv->flush();
}

template class BasicPushRunner<InProcessLoop>;
template class BasicPushRunner<CanLoop>;

}  // namespace icub::hil
