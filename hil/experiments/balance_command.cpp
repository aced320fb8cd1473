#include "hil/experiments/balance_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "firmware_if/yaml_reader.hpp"
#include "hil/experiments/csv_row.hpp"
#include "hil/experiments/recovery.hpp"
#include "hil/experiments/run_files.hpp"
#include "hil/sil/inprocess_loop.hpp"
#include "hil/sil/sim_truth.hpp"
#include "model/centroidal.hpp"
#include "model/foot_geometry.hpp"
#include "model/kinematics.hpp"
#include "sim/standing.hpp"

namespace icub::hil {
namespace {

using control::Phase;

constexpr double kDefaultDuration_s = 8.0;
constexpr double kPushDuration_s = 0.1;
constexpr double kPushDelay_s = 2.0;             // default push: this long after one-foot balance
constexpr double kSettleDelay_s = kMinSettle_s;  // recovered: standing this long after the push
constexpr double kAfterFall_s = 0.5;  // the run goes on this long after a fall, for the log

// One row of the balance run's CSV.
struct BalanceCsvRecord {
  double time_s = 0.0;
  double phase = 0.0;                             // control::Phase's value
  double faults = 0.0;                            // the command's FaultBit mask
  model::Vec3 com = model::Vec3::Zero();          // true, world, m
  model::Vec3 com_est = model::Vec3::Zero();      // the estimator's
  model::Vec3 com_ref = model::Vec3::Zero();      // the controller's reference
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();  // true
  Eigen::Vector2d icp_est = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_est = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_qp = Eigen::Vector2d::Zero();   // the QP's global CoP
  double l_fn_est_N = 0.0, r_fn_est_N = 0.0;          // estimated normal forces
  double l_fz_N = 0.0, r_fz_N = 0.0;                  // true contact forces
  double r_clearance_m = 0.0;                         // the right foot's lowest corner
  double l_foot_y_min_m = 0.0, l_foot_y_max_m = 0.0;  // the left foot's extent, world y
  model::Vec3 push_N = model::Vec3::Zero();
  double max_abs_tau_Nm = 0.0;
  model::JointVector tau_cmd_Nm = model::JointVector::Zero();
};

// The columns (hil/runtime/csv_columns.hpp): header and rows from this one list.
template <class V>
void visit_columns(V& v, const BalanceCsvRecord& r) {
  v.column("time_s", r.time_s);
  v.column("phase", r.phase);
  v.column("faults", r.faults);
  v.axes("com_", "xyz", "_m", r.com);
  v.axes("com_est_", "xyz", "_m", r.com_est);
  v.axes("com_ref_", "xyz", "_m", r.com_ref);
  v.axes("icp_", "xy", "_m", r.icp);
  v.axes("icp_est_", "xy", "_m", r.icp_est);
  v.axes("cop_est_", "xy", "_m", r.cop_est);
  v.axes("cop_qp_", "xy", "_m", r.cop_qp);
  v.column("l_fn_est_N", r.l_fn_est_N);
  v.column("r_fn_est_N", r.r_fn_est_N);
  v.column("l_fz_N", r.l_fz_N);
  v.column("r_fz_N", r.r_fz_N);
  v.column("r_clearance_m", r.r_clearance_m);
  v.column("l_foot_y_min_m", r.l_foot_y_min_m);
  v.column("l_foot_y_max_m", r.l_foot_y_max_m);
  v.axes("push_f", "xyz", "_N", r.push_N);
  v.column("max_abs_tau_Nm", r.max_abs_tau_Nm);
  v.joints("tau_cmd_", "_Nm", r.tau_cmd_Nm);
}

void validate(const BalanceOptions& o) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(std::isfinite(o.duration_s) && o.duration_s >= 0.0, "--duration: expected a number > 0");
  require(o.rate_hz == 1000 || o.rate_hz == 100,
          "--rate: expected 1000 or 100 (Hz, the controller's profiles)");
  require(std::isfinite(o.one_foot_at_s),
          "--one-foot-at: expected a number (negative: stay on two feet)");
  require(std::isfinite(o.push_impulse_Ns) && o.push_impulse_Ns >= 0.0,
          "--push-impulse: expected a number >= 0 (N s)");
  require(std::isfinite(o.push_j0_fraction) && o.push_j0_fraction >= 0.0,
          "--push-j0: expected a number >= 0");
  require(!(o.push_impulse_Ns > 0.0 && o.push_j0_fraction > 0.0),
          "--push-impulse and --push-j0: give one of them");
  require(std::isfinite(o.push_at_s), "--push-at: expected a number >= 0 (s)");
  const double n = std::hypot(o.push_direction_xy[0], o.push_direction_xy[1]);
  require(std::isfinite(n) && n > 1e-9, "--push-direction: expected a non-zero vector X Y");
  require(o.every >= 1, "--every: expected an integer >= 1");
  require(o.precision >= 1 && o.precision <= 17, "--precision: expected an integer in 1..17");
}

// The loop's configuration: the 1000 Hz profile, or the paper's 100 Hz one with the plant on the
// same 0.25 ms physics step.
InProcessLoopConfig balance_loop_config(const BalanceOptions& o) {
  InProcessLoopConfig config;
  config.sensors.seed = o.seed;
  if (o.rate_hz == 100) {
    config.controller = control::controller_config_100hz();
    config.sim.period_s = 0.01;
    config.sim.substeps = 40;
  }
  return config;
}

// One balance run: the loop, the truth, and what the summary gathers tick by tick.
class BalanceRun {
 public:
  BalanceRun(const BalanceOptions& o, std::ostream* csv, std::ostream* progress)
      : o_(o),
        csv_(csv),
        progress_(progress),
        config_(balance_loop_config(o)),
        loop_(std::make_unique<InProcessLoop>(config_)),
        sim_(loop_->sim()),
        controller_(loop_->controller()),
        plant_(sim_.model()),
        period_(config_.sim.period_s),
        truth_(std::make_unique<Truth>()),
        standing_(sim::StandingConfig{}),
        one_foot_(o.one_foot_at_s >= 0.0),
        end_s_(o.duration_s > 0.0 ? o.duration_s : kDefaultDuration_s),
        row_(o.precision) {
    update_truth(sim_, *truth_);
    plan_push();
    com_before_push_ = truth_->data.p_WCom;
  }

  BalanceSummary run();

 private:
  void plan_push() noexcept;
  void schedule_push(double start_s) noexcept;
  void tick(std::int64_t n);
  // The ICP's margin inside the support the phase stands on; false in a phase without one.
  bool support_margin(Phase phase, double& margin) noexcept;
  void track_torque_step(std::int64_t n, const control::Command& cmd, double t) noexcept;
  void track_push(const model::Vec3& com, double t, Phase phase, bool have_margin,
                  double margin) noexcept;
  void write_row(const control::Command& cmd, double t, int phase_index);
  void report_progress(const control::Command& cmd, const model::Vec3& com, double t);
  void finish(double wall_s) noexcept;

  const BalanceOptions& o_;
  std::ostream* csv_;
  std::ostream* progress_;
  InProcessLoopConfig config_;
  std::unique_ptr<InProcessLoop> loop_;
  sim::Simulator& sim_;
  control::Controller& controller_;
  const model::Model& plant_;
  double period_;
  std::unique_ptr<Truth> truth_;

  BalanceSummary s_;
  sim::StandingMonitor standing_;
  RecoveryEvidence push_evidence_;
  Phase last_phase_ = Phase::kStartup;
  sim::Push push_;
  bool push_scheduled_ = false;
  bool one_foot_;
  double end_s_;

  CsvRow row_;
  BalanceCsvRecord rec_;
  model::JointVector tau_prev_ = model::JointVector::Zero();
  model::Vec3 com_before_push_ = model::Vec3::Zero();
  double min_clear_ = 1e9, min_single_ = 1e9, min_double_ = 1e9, min_push_margin_ = 1e9;
  double max_excursion_ = 0.0;
  std::int64_t one_foot_ticks_ = 0;
  std::int64_t next_progress_s_ = 1;
};

// The push's impulse (given, or a fraction of J0), direction and start.
void BalanceRun::plan_push() noexcept {
  // J0 = m w0 r_max (docs/design.md, targets), r_max the CoP's reach toward -y.
  const double z0 = truth_->data.p_WCom.z();
  s_.j0_Ns = plant_.total_mass_kg * std::sqrt(plant_.gravity_W.norm() / z0) *
             -controller_.config().contact.cop_rectangle.y_min;
  s_.push_impulse_Ns =
      o_.push_j0_fraction > 0.0 ? o_.push_j0_fraction * s_.j0_Ns : o_.push_impulse_Ns;
  const double dn = std::hypot(o_.push_direction_xy[0], o_.push_direction_xy[1]);
  s_.push_direction_xy = {o_.push_direction_xy[0] / dn, o_.push_direction_xy[1] / dn};
  s_.push_duration_s = kPushDuration_s;

  push_.direction_W = model::Vec3(s_.push_direction_xy[0], s_.push_direction_xy[1], 0.0);
  push_.duration_s = kPushDuration_s;
  push_.force_N = s_.push_impulse_Ns / kPushDuration_s;
  if (s_.push_impulse_Ns > 0.0) {
    if (o_.push_at_s >= 0.0) {
      schedule_push(o_.push_at_s);
    } else if (!one_foot_) {
      schedule_push(kPushDelay_s);
    }  // else: when one-foot balance is reached
  }
}

// Schedules the push and, with the default duration, makes room to judge it.
void BalanceRun::schedule_push(double start_s) noexcept {
  push_.start_s = start_s;
  push_scheduled_ = sim_.add_push(push_);
  s_.push_start_s = start_s;
  const double judge_s = start_s + kPushDuration_s + kSettleDelay_s;
  if (o_.duration_s <= 0.0 && judge_s + period_ > end_s_) {
    end_s_ = judge_s + period_;
    s_.duration_extended = true;
  }
}

BalanceSummary BalanceRun::run() {
  if (csv_ != nullptr) *csv_ << csv_header<BalanceCsvRecord>() << '\n';
  const auto wall_start = std::chrono::steady_clock::now();
  for (std::int64_t n = 1;; ++n) {
    if (sim_.state().time_s + 0.5 * period_ >= end_s_) break;
    if (s_.fall.fallen && sim_.state().time_s >= s_.fall_time_s + kAfterFall_s) break;
    if (s_.diverged_s >= 0.0) break;
    if (one_foot_ && s_.one_foot_requested_s < 0.0 &&
        sim_.state().time_s + 0.5 * period_ >= o_.one_foot_at_s) {
      controller_.request_one_foot_balance();
      s_.one_foot_requested_s = sim_.state().time_s;
    }
    tick(n);
  }
  if (csv_ != nullptr) csv_->flush();
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall_start;
  finish(wall.count());
  return s_;
}

// One controller period: the phase, the support, the torques, the push, the fall, the log.
void BalanceRun::tick(std::int64_t n) {
  const control::Command& cmd = loop_->step();
  const double t = sim_.state().time_s;
  update_truth(sim_, *truth_);
  const model::Vec3& com = truth_->data.p_WCom;
  const auto phase_index = static_cast<int>(cmd.phase);
  if (s_.phase_entered_s[phase_index] < 0.0) s_.phase_entered_s[phase_index] = t;
  s_.final_phase = cmd.phase;
  s_.faults = cmd.faults;
  if (cmd.phase == Phase::kSafeStop && s_.safe_stop_s < 0.0) s_.safe_stop_s = t;

  if (cmd.phase == Phase::kOneFootBalance) {
    if (s_.push_impulse_Ns > 0.0 && !push_scheduled_ && o_.push_at_s < 0.0) {
      schedule_push(t + kPushDelay_s);
    }
    ++one_foot_ticks_;
    min_clear_ = std::min(min_clear_, lowest_corner_z(*truth_, model::Foot::kRight));
  }

  if (!s_.fall.fallen) {
    const sim::FallStatus f = sim::detect_fall(plant_, truth_->data, sim::FallThresholds{});
    if (f.fallen) {
      s_.fall = f;
      s_.fall_time_s = t;
    }
  }
  if (s_.diverged_s < 0.0 && sim_.divergence() != sim::Divergence::kNone) {
    s_.diverged_s = sim_.diverged_at_s();
    s_.divergence = sim_.divergence();
  }
  s_.standing_at_end = standing_.update(sim_, truth_->data);

  double margin = 0.0;
  const bool have_margin = support_margin(cmd.phase, margin);
  track_torque_step(n, cmd, t);
  track_push(com, t, cmd.phase, have_margin, margin);
  last_phase_ = cmd.phase;

  if (csv_ != nullptr && n % o_.every == 0) write_row(cmd, t, phase_index);
  if (progress_ != nullptr && t + 0.5 * period_ >= static_cast<double>(next_progress_s_)) {
    report_progress(cmd, com, t);
  }
}

bool BalanceRun::support_margin(Phase phase, double& margin) noexcept {
  if (phase == Phase::kLiftSwing || phase == Phase::kOneFootBalance) {
    std::array<Eigen::Vector2d, 4> pts;
    foot_corners_xy(*truth_, model::Foot::kLeft, pts.data());
    margin = hull_margin(pts, truth_->icp);
    min_single_ = std::min(min_single_, margin);
    ++s_.single_support_ticks;
    return true;
  }
  if (phase == Phase::kTwoFeetBalance || phase == Phase::kShiftCom ||
      phase == Phase::kUnloadSwing) {
    std::array<Eigen::Vector2d, 8> pts;
    foot_corners_xy(*truth_, model::Foot::kLeft, pts.data());
    foot_corners_xy(*truth_, model::Foot::kRight, pts.data() + 4);
    margin = hull_margin(pts, truth_->icp);
    min_double_ = std::min(min_double_, margin);
    ++s_.double_support_ticks;
    return true;
  }
  return false;
}

// The largest torque step, from the controller's second tick on: the first one follows the
// start-up posture hold.
void BalanceRun::track_torque_step(std::int64_t n, const control::Command& cmd, double t) noexcept {
  if (n >= 2) {
    Eigen::Index j = 0;
    const double step = (cmd.tau_Nm - tau_prev_).cwiseAbs().maxCoeff(&j);
    if (step > s_.max_torque_step_Nm) {
      s_.max_torque_step_Nm = step;
      s_.max_torque_step_joint = static_cast<int>(j);
      s_.max_torque_step_time_s = t;
    }
  }
  tau_prev_ = cmd.tau_Nm;
}

// The push: where the CoM was before, how far it went, whether it was recovered
// (hil/experiments/recovery.hpp).
void BalanceRun::track_push(const model::Vec3& com, double t, Phase phase, bool have_margin,
                            double margin) noexcept {
  if (!push_scheduled_) return;
  if (t < push_.start_s) {
    com_before_push_ = com;
    return;
  }
  s_.push_applied = true;
  max_excursion_ = std::max(max_excursion_, (com - com_before_push_).head<2>().norm());
  if (have_margin) min_push_margin_ = std::min(min_push_margin_, margin);
  if (s_.push_judged) return;
  RecoveryEvidence& e = push_evidence_;
  e.push_applied = true;
  e.push_end_s = push_.start_s + kPushDuration_s;
  if (phase == Phase::kTouchdown && last_phase_ != Phase::kTouchdown) e.last_touchdown_s = t;
  e.step_under_way = phase == Phase::kStep;
  e.fall_s = s_.fall.fallen ? s_.fall_time_s : -1.0;
  e.safe_stop_s = s_.safe_stop_s;
  e.diverged_s = s_.diverged_s;
  const double due = recovery_judgement_s(e, kSettleDelay_s);
  // With the default duration the run lasts until the judgement (a step moves it).
  if (o_.duration_s <= 0.0 && due >= 0.0 && due + period_ > end_s_) {
    end_s_ = due + period_;
    s_.duration_extended = true;
  }
  if (due < 0.0 || t + 0.5 * period_ < due) {
    s_.push_failures = recovery_failures(e, kSettleDelay_s);
    return;
  }
  e.judged_at_s = t;
  e.standing = s_.standing_at_end.standing;
  s_.push_judged = true;
  s_.push_judged_at_s = t;
  s_.push_standing = s_.standing_at_end;
  s_.push_settle_speed_mps = truth_->data.v_WCom.head<2>().norm();
  s_.push_failures = recovery_failures(e, kSettleDelay_s);
  s_.push_rejected = s_.push_failures == 0;
}

void BalanceRun::write_row(const control::Command& cmd, double t, int phase_index) {
  const control::EstimatedState& est = controller_.estimate();
  const control::ControllerDiagnostics& diag = controller_.diagnostics();
  BalanceCsvRecord& rec = rec_;
  rec.time_s = t;
  rec.phase = phase_index;
  rec.faults = static_cast<double>(cmd.faults);
  rec.com = truth_->data.p_WCom;
  rec.com_est = est.p_WCom;
  rec.com_ref = diag.p_WCom_ref;
  rec.icp = truth_->icp;
  rec.icp_est = est.icp_W;
  rec.cop_est = est.cop_W.head<2>();
  rec.cop_qp = diag.cop_qp_global_W.head<2>();
  rec.l_fn_est_N = est.feet[0].normal_force_N;
  rec.r_fn_est_N = est.feet[1].normal_force_N;
  double fz[2] = {0.0, 0.0};
  for (int k = 0; k < sim::kNumContacts; ++k) fz[k / 4] += sim_.state().contacts[k].force_W.z();
  rec.l_fz_N = fz[0];
  rec.r_fz_N = fz[1];
  rec.r_clearance_m = lowest_corner_z(*truth_, model::Foot::kRight);
  std::array<Eigen::Vector2d, 4> left;
  foot_corners_xy(*truth_, model::Foot::kLeft, left.data());
  double y_min = left[0].y(), y_max = left[0].y();
  for (const Eigen::Vector2d& p : left) {
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
  rec.l_foot_y_min_m = y_min;
  rec.l_foot_y_max_m = y_max;
  rec.push_N = sim_.state().push_force_W;
  rec.max_abs_tau_Nm = cmd.tau_Nm.cwiseAbs().maxCoeff();
  rec.tau_cmd_Nm = cmd.tau_Nm;
  row_.clear();
  visit_columns(row_, rec);
  *csv_ << row_.text() << '\n';
  ++s_.rows;
}

void BalanceRun::report_progress(const control::Command& cmd, const model::Vec3& com, double t) {
  char line[320];
  std::snprintf(line, sizeof line,
                "[balance] t %6.3f s  %-17s  CoM (%+.4f, %+.4f, %.4f) m  ICP (%+.4f, %+.4f) m"
                "  faults %s%s\n",
                t, control::phase_name(cmd.phase), com.x(), com.y(), com.z(), truth_->icp.x(),
                truth_->icp.y(), fault_names(cmd.faults).c_str(), s_.fall.fallen ? "  FALLEN" : "");
  *progress_ << line << std::flush;
  ++next_progress_s_;
}

// The run's totals and minima.
void BalanceRun::finish(double wall_s) noexcept {
  s_.simulated_s = sim_.state().time_s;
  s_.wall_s = wall_s;
  s_.real_time_factor = s_.wall_s > 0.0 ? s_.simulated_s / s_.wall_s : 0.0;
  s_.one_foot_hold_s = static_cast<double>(one_foot_ticks_) * period_;
  s_.one_foot_held =
      s_.final_phase == Phase::kOneFootBalance && !s_.fall.fallen && one_foot_ticks_ > 0;
  s_.min_right_clearance_m = one_foot_ticks_ > 0 ? min_clear_ : 0.0;
  s_.min_icp_margin_single_m = s_.single_support_ticks > 0 ? min_single_ : 0.0;
  s_.min_icp_margin_double_m = s_.double_support_ticks > 0 ? min_double_ : 0.0;
  s_.push_com_excursion_m = max_excursion_;
  s_.push_min_icp_margin_m = s_.push_applied && min_push_margin_ < 1e8 ? min_push_margin_ : 0.0;
}

}  // namespace

BalanceSummary run_balance(const BalanceOptions& o, std::ostream* csv, std::ostream* progress) {
  validate(o);
  return BalanceRun(o, csv, progress).run();
}

namespace {

// The summary's push: its impulse, excursion and margin, whether it was rejected (recovered).
std::string push_lines(const BalanceSummary& s) {
  std::string out;
  char buf[512];
  auto line = [&](const char* text) { out += text; };
  if (s.push_impulse_Ns <= 0.0) {
    std::snprintf(buf, sizeof buf, "  push: none (J0 = %.3f N s)\n", s.j0_Ns);
    line(buf);
  } else if (!s.push_applied) {
    std::snprintf(buf, sizeof buf, "  push: %.3f N s (%.2f J0, J0 = %.3f N s) not applied (%s)\n",
                  s.push_impulse_Ns, s.push_impulse_Ns / s.j0_Ns, s.j0_Ns,
                  s.push_start_s < 0.0 ? "one-foot balance not reached" : "the run ended first");
    line(buf);
  } else {
    std::snprintf(buf, sizeof buf,
                  "  push: %.3f N s (%.2f J0, J0 = %.3f N s) toward (%+.2f, %+.2f) on the chest at "
                  "%.3f s for %.1f s: CoM excursion %.1f mm, ICP margin from the push on min "
                  "%.1f mm\n",
                  s.push_impulse_Ns, s.push_impulse_Ns / s.j0_Ns, s.j0_Ns, s.push_direction_xy[0],
                  s.push_direction_xy[1], s.push_start_s, s.push_duration_s,
                  s.push_com_excursion_m * 1e3, s.push_min_icp_margin_m * 1e3);
    line(buf);
    if (!s.push_judged && (s.fall.fallen || s.safe_stop_s >= 0.0)) {
      line(s.fall.fallen ? "  push rejected: NO (the robot fell)\n"
                         : "  push rejected: NO (the controller entered safe stop)\n");
    } else if (!s.push_judged) {
      line(
          "  push rejected: not judged (the run ended less than 3 s after the push or its "
          "step)\n");
    } else {
      const std::string standing = sim::describe_standing(s.push_standing);
      std::snprintf(buf, sizeof buf, "  push rejected: %s (at %.3f s: %s)\n",
                    s.push_rejected ? "yes" : "NO", s.push_judged_at_s, standing.c_str());
      line(buf);
      if (!s.push_rejected) {
        out += "    not recovered: " + recovery_failure_names(s.push_failures) + "\n";
      }
    }
  }
  return out;
}

}  // namespace

std::string format_balance_summary(const BalanceSummary& s) {
  std::string out;
  char buf[512];
  auto line = [&](const char* text) { out += text; };

  std::snprintf(buf, sizeof buf, "balance: %.3f s simulated in %.2f s (real-time factor %.1f)%s\n",
                s.simulated_s, s.wall_s, s.real_time_factor,
                s.duration_extended ? ", extended past 8 s to judge the push" : "");
  line(buf);

  std::string phases;
  for (int p = 0; p < kNumPhases; ++p) {
    if (s.phase_entered_s[p] < 0.0) continue;
    std::snprintf(buf, sizeof buf, "%s%s %.3f s", phases.empty() ? "" : ", ",
                  control::phase_name(static_cast<Phase>(p)), s.phase_entered_s[p]);
    phases += buf;
  }
  out += "  phases reached: " + phases + "\n";

  if (s.one_foot_requested_s < 0.0) {
    line("  one-foot balance: not requested (two feet)\n");
  } else if (s.one_foot_hold_s <= 0.0) {
    std::snprintf(buf, sizeof buf, "  one-foot balance: requested at %.3f s, NOT reached\n",
                  s.one_foot_requested_s);
    line(buf);
  } else {
    std::snprintf(buf, sizeof buf,
                  "  one-foot balance: requested at %.3f s, %s (%.3f s on the left foot)\n"
                  "  right foot clearance in one-foot balance: min %.1f mm\n",
                  s.one_foot_requested_s, s.one_foot_held ? "held to the end" : "NOT held",
                  s.one_foot_hold_s, s.min_right_clearance_m * 1e3);
    line(buf);
  }
  if (s.single_support_ticks > 0) {
    std::snprintf(buf, sizeof buf,
                  "  ICP margin inside the left foot (lift and one-foot balance): min %.1f mm\n",
                  s.min_icp_margin_single_m * 1e3);
    line(buf);
  }
  if (s.double_support_ticks > 0) {
    std::snprintf(buf, sizeof buf, "  ICP margin inside the two feet's hull: min %.1f mm\n",
                  s.min_icp_margin_double_m * 1e3);
    line(buf);
  }
  std::snprintf(buf, sizeof buf, "  max torque step: %.3f N m per tick (%s at %.3f s)\n",
                s.max_torque_step_Nm,
                s.max_torque_step_joint >= 0 ? model::kJointNames[s.max_torque_step_joint] : "-",
                s.max_torque_step_time_s);
  line(buf);

  out += push_lines(s);
  out += "  faults: " + fault_names(s.faults) + "\n";
  out += "  at the end: " + sim::describe_standing(s.standing_at_end) + "\n";
  if (s.diverged_s >= 0.0) {
    std::snprintf(buf, sizeof buf,
                  "  DIVERGED at t = %.6f s (%s): the simulation stopped, the run is not judged\n",
                  s.diverged_s, sim::to_string(s.divergence));
    line(buf);
  }
  if (s.fall.fallen) {
    std::snprintf(buf, sizeof buf, "  fall: YES, %s at %.3f s%s%s\n", sim::to_string(s.fall.reason),
                  s.fall_time_s, s.fall.body >= 0 ? ", body " : "",
                  s.fall.body >= 0 ? model::generated::kBodies[s.fall.body].name : "");
    line(buf);
  } else {
    line("  fall: no\n");
  }
  std::snprintf(buf, sizeof buf, "  final phase: %s\n", control::phase_name(s.final_phase));
  line(buf);
  if (s.fall.fallen) line("FAILED: the robot fell\n");
  if (s.final_phase == Phase::kSafeStop) {
    std::snprintf(buf, sizeof buf,
                  "FAILED: the controller ended in safe stop (entered at %.3f s)\n", s.safe_stop_s);
    line(buf);
  }
  return out;
}

bool plot_balance(const std::string& csv_path, const std::string& png_path, std::ostream& err) {
  return run_plot_script(plot_script("plot_balance.py"), csv_path, png_path, "icub-sil balance",
                         err);
}

int balance_command(const BalanceOptions& options, std::ostream& out, std::ostream& err) {
  try {
    validate(options);
    if (!options.csv_path.empty()) check_writable(options.csv_path, "CSV file");
    if (!options.plot_path.empty()) {
      check_writable(options.plot_path, "plot file");
      plot_script("plot_balance.py");  // a missing plot tool stops before the run, not after
    }
    std::string csv_path = options.csv_path;
    BalanceOptions run_options = options;
    std::unique_ptr<TempCsv> temp_csv;
    if (csv_path.empty() && !options.plot_path.empty()) {
      // The plot reads a CSV: a temporary one, removed afterwards.
      temp_csv = std::make_unique<TempCsv>("icub-sil-balance");
      csv_path = temp_csv->path();
      run_options.every = 1;
    }

    std::unique_ptr<std::ofstream> csv;
    if (!csv_path.empty()) {
      csv = std::make_unique<std::ofstream>(csv_path, std::ios::binary | std::ios::trunc);
      if (!*csv) throw std::runtime_error(csv_path + ": cannot open the CSV file for writing");
    }
    const BalanceSummary summary =
        run_balance(run_options, csv.get(), options.progress ? &err : nullptr);
    if (csv) {
      csv->close();
      if (!*csv) throw std::runtime_error(csv_path + ": error while writing the CSV file");
    }
    out << format_balance_summary(summary);
    if (!options.csv_path.empty()) {
      out << "  CSV: " << options.csv_path << " (" << summary.rows << " rows)\n";
    }
    if (!options.plot_path.empty()) {
      if (plot_balance(csv_path, options.plot_path, err)) {
        out << "  plot: " << options.plot_path << '\n';
      } else {
        out << "  plot: skipped (see the warning)\n";
      }
    }
    if (summary.diverged_s >= 0.0) {
      err << "icub-sil balance: error: the simulation diverged at t = "
          << yaml::format_number(summary.diverged_s) << " s (" << sim::to_string(summary.divergence)
          << ")\n";
      return 2;
    }
    return summary.fall.fallen || summary.final_phase == Phase::kSafeStop ? 1 : 0;
  } catch (const std::exception& e) {
    err << "icub-sil balance: error: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
