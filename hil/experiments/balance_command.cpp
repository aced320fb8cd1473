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

#include "hil/experiments/csv_row.hpp"
#include "hil/sil/inprocess_loop.hpp"
#include "hil/experiments/run_files.hpp"
#include "hil/sil/sim_truth.hpp"
#include "model/centroidal.hpp"
#include "model/foot_geometry.hpp"
#include "model/kinematics.hpp"

namespace icub::hil {
namespace {

using control::Phase;

constexpr double kDefaultDuration_s = 8.0;
constexpr double kPushDuration_s = 0.1;
constexpr double kPushDelay_s = 2.0;    // default push: this long after one-foot balance
constexpr double kSettleDelay_s = 2.0;  // the push is judged this long after its end
constexpr double kSettleSpeed_mps = 0.01;
constexpr double kAfterFall_s = 0.5;  // the run goes on this long after a fall, for the log

// One row of the balance run's CSV.
struct BalanceCsvRecord {
  double time_s = 0.0;
  double phase = 0.0;   // control::Phase's value
  double faults = 0.0;  // the command's FaultBit mask
  model::Vec3 com = model::Vec3::Zero();      // true, world, m
  model::Vec3 com_est = model::Vec3::Zero();  // the estimator's
  model::Vec3 com_ref = model::Vec3::Zero();  // the controller's reference
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();  // true
  Eigen::Vector2d icp_est = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_est = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_qp = Eigen::Vector2d::Zero();  // the QP's global CoP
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

}  // namespace

BalanceSummary run_balance(const BalanceOptions& o, std::ostream* csv, std::ostream* progress) {
  validate(o);
  InProcessLoopConfig config;
  config.sensors.seed = o.seed;
  if (o.rate_hz == 100) {
    // The paper's rate: the 100 Hz profile, the plant on the same 0.25 ms physics step.
    config.controller = control::controller_config_100hz();
    config.sim.period_s = 0.01;
    config.sim.substeps = 40;
  }
  const auto loop = std::make_unique<InProcessLoop>(config);
  sim::Simulator& sim = loop->sim();
  control::Controller& controller = loop->controller();
  const model::Model& plant = sim.model();
  const double period = config.sim.period_s;
  const auto truth = std::make_unique<Truth>();
  update_truth(sim, *truth);

  BalanceSummary s;
  // J0 = m w0 r_max (docs/design.md, targets), r_max the CoP's reach toward -y.
  const double z0 = truth->data.p_WCom.z();
  s.j0_Ns = plant.total_mass_kg * std::sqrt(plant.gravity_W.norm() / z0) *
            -controller.config().contact.cop_rectangle.y_min;
  s.push_impulse_Ns = o.push_j0_fraction > 0.0 ? o.push_j0_fraction * s.j0_Ns : o.push_impulse_Ns;
  const double dn = std::hypot(o.push_direction_xy[0], o.push_direction_xy[1]);
  s.push_direction_xy = {o.push_direction_xy[0] / dn, o.push_direction_xy[1] / dn};
  s.push_duration_s = kPushDuration_s;

  sim::Push push;
  push.direction_W = model::Vec3(s.push_direction_xy[0], s.push_direction_xy[1], 0.0);
  push.duration_s = kPushDuration_s;
  push.force_N = s.push_impulse_Ns / kPushDuration_s;
  bool push_scheduled = false;
  const bool one_foot = o.one_foot_at_s >= 0.0;
  double end_s = o.duration_s > 0.0 ? o.duration_s : kDefaultDuration_s;
  // Schedules the push and, with the default duration, makes room to judge it.
  auto schedule_push = [&](double start_s) noexcept {
    push.start_s = start_s;
    push_scheduled = sim.add_push(push);
    s.push_start_s = start_s;
    const double judge_s = start_s + kPushDuration_s + kSettleDelay_s;
    if (o.duration_s <= 0.0 && judge_s + period > end_s) {
      end_s = judge_s + period;
      s.duration_extended = true;
    }
  };
  if (s.push_impulse_Ns > 0.0) {
    if (o.push_at_s >= 0.0) {
      schedule_push(o.push_at_s);
    } else if (!one_foot) {
      schedule_push(kPushDelay_s);
    }  // else: when one-foot balance is reached
  }

  if (csv != nullptr) *csv << csv_header<BalanceCsvRecord>() << '\n';

  CsvRow row(o.precision);
  BalanceCsvRecord rec;
  model::JointVector tau_prev = model::JointVector::Zero();
  model::Vec3 com_before_push = truth->data.p_WCom;
  double min_clear = 1e9, min_single = 1e9, min_double = 1e9, min_push_margin = 1e9;
  double max_excursion = 0.0;
  std::int64_t one_foot_ticks = 0;
  std::int64_t next_progress_s = 1;
  const auto wall_start = std::chrono::steady_clock::now();

  for (std::int64_t n = 1;; ++n) {
    if (sim.state().time_s + 0.5 * period >= end_s) break;
    if (s.fall.fallen && sim.state().time_s >= s.fall_time_s + kAfterFall_s) break;
    if (one_foot && s.one_foot_requested_s < 0.0 &&
        sim.state().time_s + 0.5 * period >= o.one_foot_at_s) {
      controller.request_one_foot_balance();
      s.one_foot_requested_s = sim.state().time_s;
    }

    const control::Command& cmd = loop->step();
    const double t = sim.state().time_s;
    update_truth(sim, *truth);
    const model::Vec3& com = truth->data.p_WCom;
    const auto phase_index = static_cast<int>(cmd.phase);
    if (s.phase_entered_s[phase_index] < 0.0) s.phase_entered_s[phase_index] = t;
    s.final_phase = cmd.phase;
    s.faults = cmd.faults;
    if (cmd.phase == Phase::kSafeStop && s.safe_stop_s < 0.0) s.safe_stop_s = t;

    if (cmd.phase == Phase::kOneFootBalance) {
      if (s.push_impulse_Ns > 0.0 && !push_scheduled && o.push_at_s < 0.0) {
        schedule_push(t + kPushDelay_s);
      }
      ++one_foot_ticks;
      min_clear = std::min(min_clear, lowest_corner_z(*truth, model::Foot::kRight));
    }

    // ICP margin inside the support the phase stands on.
    double margin = 0.0;
    bool have_margin = true;
    if (cmd.phase == Phase::kLiftRight || cmd.phase == Phase::kOneFootBalance) {
      std::array<Eigen::Vector2d, 4> pts;
      foot_corners_xy(*truth, model::Foot::kLeft, pts.data());
      margin = hull_margin(pts, truth->icp);
      min_single = std::min(min_single, margin);
      ++s.single_support_ticks;
    } else if (cmd.phase == Phase::kTwoFeetBalance || cmd.phase == Phase::kShiftComToLeft ||
               cmd.phase == Phase::kUnloadRight) {
      std::array<Eigen::Vector2d, 8> pts;
      foot_corners_xy(*truth, model::Foot::kLeft, pts.data());
      foot_corners_xy(*truth, model::Foot::kRight, pts.data() + 4);
      margin = hull_margin(pts, truth->icp);
      min_double = std::min(min_double, margin);
      ++s.double_support_ticks;
    } else {
      have_margin = false;
    }

    // From the controller's second tick on: the first one follows the start-up posture hold.
    if (n >= 2) {
      Eigen::Index j = 0;
      const double step = (cmd.tau_Nm - tau_prev).cwiseAbs().maxCoeff(&j);
      if (step > s.max_torque_step_Nm) {
        s.max_torque_step_Nm = step;
        s.max_torque_step_joint = static_cast<int>(j);
        s.max_torque_step_time_s = t;
      }
    }
    tau_prev = cmd.tau_Nm;

    // The push: where the CoM was before, how far it went, whether it settled.
    if (push_scheduled) {
      if (t < push.start_s) {
        com_before_push = com;
      } else {
        s.push_applied = true;
        max_excursion = std::max(max_excursion, (com - com_before_push).head<2>().norm());
        if (have_margin) min_push_margin = std::min(min_push_margin, margin);
        if (!s.push_judged && t + 0.5 * period >= push.start_s + kPushDuration_s + kSettleDelay_s) {
          s.push_judged = true;
          s.push_settle_speed_mps = truth->data.v_WCom.head<2>().norm();
          s.push_rejected =
              s.push_settle_speed_mps < kSettleSpeed_mps && !s.fall.fallen && s.safe_stop_s < 0.0;
        }
      }
    }

    if (!s.fall.fallen) {
      const sim::FallStatus f = sim::detect_fall(plant, truth->data, sim::FallThresholds{});
      if (f.fallen) {
        s.fall = f;
        s.fall_time_s = t;
      }
    }

    const control::EstimatedState& est = controller.estimate();
    const control::ControllerDiagnostics& diag = controller.diagnostics();
    if (csv != nullptr && n % o.every == 0) {
      rec.time_s = t;
      rec.phase = phase_index;
      rec.faults = static_cast<double>(cmd.faults);
      rec.com = com;
      rec.com_est = est.p_WCom;
      rec.com_ref = diag.p_WCom_ref;
      rec.icp = truth->icp;
      rec.icp_est = est.icp_W;
      rec.cop_est = est.cop_W.head<2>();
      rec.cop_qp = diag.cop_qp_global_W.head<2>();
      rec.l_fn_est_N = est.feet[0].normal_force_N;
      rec.r_fn_est_N = est.feet[1].normal_force_N;
      double fz[2] = {0.0, 0.0};
      for (int k = 0; k < sim::kNumContacts; ++k) fz[k / 4] += sim.state().contacts[k].force_W.z();
      rec.l_fz_N = fz[0];
      rec.r_fz_N = fz[1];
      rec.r_clearance_m = lowest_corner_z(*truth, model::Foot::kRight);
      std::array<Eigen::Vector2d, 4> left;
      foot_corners_xy(*truth, model::Foot::kLeft, left.data());
      double y_min = left[0].y(), y_max = left[0].y();
      for (const Eigen::Vector2d& p : left) {
        y_min = std::min(y_min, p.y());
        y_max = std::max(y_max, p.y());
      }
      rec.l_foot_y_min_m = y_min;
      rec.l_foot_y_max_m = y_max;
      rec.push_N = sim.state().push_force_W;
      rec.max_abs_tau_Nm = cmd.tau_Nm.cwiseAbs().maxCoeff();
      rec.tau_cmd_Nm = cmd.tau_Nm;
      row.clear();
      visit_columns(row, rec);
      *csv << row.text() << '\n';
      ++s.rows;
    }

    if (progress != nullptr && t + 0.5 * period >= static_cast<double>(next_progress_s)) {
      char line[320];
      std::snprintf(line, sizeof line,
                    "[balance] t %6.3f s  %-17s  CoM (%+.4f, %+.4f, %.4f) m  ICP (%+.4f, %+.4f) m"
                    "  faults %s%s\n",
                    t, control::phase_name(cmd.phase), com.x(), com.y(), com.z(), truth->icp.x(),
                    truth->icp.y(), fault_names(cmd.faults).c_str(),
                    s.fall.fallen ? "  FALLEN" : "");
      *progress << line << std::flush;
      ++next_progress_s;
    }
  }
  if (csv != nullptr) csv->flush();

  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall_start;
  s.simulated_s = sim.state().time_s;
  s.wall_s = wall.count();
  s.real_time_factor = s.wall_s > 0.0 ? s.simulated_s / s.wall_s : 0.0;
  s.one_foot_hold_s = static_cast<double>(one_foot_ticks) * period;
  s.one_foot_held = s.final_phase == Phase::kOneFootBalance && !s.fall.fallen && one_foot_ticks > 0;
  s.min_right_clearance_m = one_foot_ticks > 0 ? min_clear : 0.0;
  s.min_icp_margin_single_m = s.single_support_ticks > 0 ? min_single : 0.0;
  s.min_icp_margin_double_m = s.double_support_ticks > 0 ? min_double : 0.0;
  s.push_com_excursion_m = max_excursion;
  s.push_min_icp_margin_m = s.push_applied && min_push_margin < 1e8 ? min_push_margin : 0.0;
  return s;
}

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
      line("  push rejected: not judged (the run ended less than 2 s after the push)\n");
    } else {
      std::snprintf(buf, sizeof buf,
                    "  push rejected: %s (2 s after the push: CoM speed %.2f mm/s, limit 10)\n",
                    s.push_rejected ? "yes" : "NO", s.push_settle_speed_mps * 1e3);
      line(buf);
    }
  }
  out += "  faults: " + fault_names(s.faults) + "\n";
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
    return summary.fall.fallen || summary.final_phase == Phase::kSafeStop ? 1 : 0;
  } catch (const std::exception& e) {
    err << "icub-sil balance: error: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
