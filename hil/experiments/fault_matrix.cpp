#include "hil/experiments/fault_matrix.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "hil/experiments/push_runner.hpp"
#include "hil/experiments/run_files.hpp"
#include "hil/runtime/json_report.hpp"

namespace icub::hil {
namespace {

constexpr double kEps = 1e-9;

// The heel strike and its bounce (30 ms later) can saturate or spike the landing foot's F/T for a
// frame or two, and the controller rightly degrades for them: degradation this close to the
// touchdown is the landing's, not the fault's, unless the fault is on an F/T.
constexpr double kLandingWindow_s = 0.05;

FaultReaction reaction_seen(const FaultScenario& s, const FaultObservation& o,
                            const PushResult& push) noexcept {
  if (o.safe_stop_s >= 0.0) return FaultReaction::kSafeStop;
  const bool ft_fault = s.kind == FaultKind::kFtSpike || s.kind == FaultKind::kFtLoss;
  const int n = std::min(o.degraded_count, static_cast<int>(o.degraded_at_s.size()));
  for (int k = 0; k < n; ++k) {
    const double t = o.degraded_at_s[static_cast<std::size_t>(k)];
    const bool landing =
        push.touched_down && std::abs(t - push.touchdown_s) <= kLandingWindow_s + kEps;
    if (ft_fault || !landing) return FaultReaction::kDegrade;
  }
  return FaultReaction::kRideThrough;
}

void judge(FaultMatrixRow& r, const control::ControllerConfig& c) {
  const FaultScenario& s = r.scenario;
  const FaultObservation& o = r.observed;
  std::string why;
  auto fail = [&why](const std::string& what) { why += (why.empty() ? "" : "; ") + what; };
  if (o.start_s < 0.0) fail("the fault never started (the run ended first)");
  r.latency_s = o.detected_s >= 0.0 && o.first_hit_s >= 0.0 ? o.detected_s - o.first_hit_s : -1.0;
  const double bound = s.expect.detection_bound_s;
  r.detected_ok = bound < 0.0 || (o.detected_s >= 0.0 && r.latency_s <= bound + kEps);
  if (s.kind == FaultKind::kCorruptPayload || s.kind == FaultKind::kWrongDlc) {
    // Not every hit frame is detectable (a flip in a low bit, a DLC another valid length of the
    // same message): the bound is that every rejection falls in the period of its frame.
    r.detected_ok = o.detected_s >= 0.0 && o.detections_in_the_hit_period;
  }
  if (!r.detected_ok) {
    char b[160];
    std::snprintf(
        b, sizeof b, "detected %s (bound %.1f ms)",
        o.detected_s < 0.0 ? "never" : (std::to_string(1e3 * r.latency_s) + " ms").c_str(),
        1e3 * bound);
    fail(b);
  }
  r.reaction = reaction_seen(s, o, r.push);
  r.reaction_ok = r.reaction == s.expect.reaction;
  if (r.reaction_ok && r.reaction == FaultReaction::kSafeStop && o.detected_s >= 0.0) {
    // The controller rides a bad source through for max_invalid_input_ticks, then stops.
    const double allowance = (c.safety.max_invalid_input_ticks + 1) * c.period_s;
    if (o.safe_stop_s - o.detected_s > allowance + kEps) {
      r.reaction_ok = false;
      fail("safe stop " + std::to_string(1e3 * (o.safe_stop_s - o.detected_s)) +
           " ms after the detection (allowance " + std::to_string(1e3 * allowance) + " ms)");
    }
  } else if (!r.reaction_ok) {
    fail(std::string("reaction ") + fault_reaction_name(r.reaction) + ", expected " +
         fault_reaction_name(s.expect.reaction) + " (degraded bits 0x" +
         std::to_string(o.degraded_bits) + " from " + std::to_string(o.degraded_s) +
         " s, touchdown " + std::to_string(r.push.touchdown_s) + " s, " +
         std::to_string(o.degraded_count) + " ticks, safe stop " + std::to_string(o.safe_stop_s) +
         " s, faults 0x" + std::to_string(r.push.faults) + ")");
  }
  r.torques_ok = o.torques_ok;
  if (!r.torques_ok) fail("a torque command was non-finite or beyond its limit");
  r.recovery_ok = !s.expect.recovers || r.push.recovered;
  if (!r.recovery_ok) fail("the push was not recovered");
  r.why = why;
}

}  // namespace

double push_start_s(const PushExperiment& e) {
  auto runner = std::make_unique<CanPushRunner>(e);
  if (!runner->run_setup(nullptr, nullptr)) {
    throw std::runtime_error("fault matrix: the experiment's set-up fails without faults");
  }
  return runner->loop().sim().state().time_s;
}

FaultMatrixRow run_fault_scenario(const FaultScenario& s, const PushExperiment& e,
                                  double push_start) {
  FaultMatrixRow row;
  row.scenario = s;
  PushLoopOptions o;
  o.fault_ports = true;
  o.fault_seed = s.parameters.seed;
  auto runner = std::make_unique<CanPushRunner>(e, o);
  const double period = runner->loop().controller().config().period_s;
  const double start =
      s.when.from == FaultClock::kPush ? push_start + s.when.start_s : s.when.start_s;
  FaultInjector injector(s, std::max(start, 0.0), period);
  injector.attach(runner->loop());
  // A failed set-up is run_push()'s to report (no push, the reason in the result).
  (void)runner->run_setup(nullptr, nullptr);
  row.push = runner->run_push(runner->default_impulse_Ns(), e.push_direction_xy, nullptr, nullptr);
  runner->loop().set_period_hook(nullptr);
  row.observed = injector.observation();
  judge(row, runner->loop().controller().config());
  return row;
}

std::string format_fault_matrix(const std::vector<FaultMatrixRow>& rows) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-22s %-20s %9s %9s  %-12s %-12s %-9s %s\n", "scenario",
                "fault", "bound ms", "seen ms", "expected", "reaction", "push", "outcome");
  out += line;
  int passed = 0;
  for (const FaultMatrixRow& r : rows) {
    char bound[16] = "-", seen[16] = "-";
    if (r.scenario.expect.detection_bound_s >= 0.0) {
      std::snprintf(bound, sizeof bound, "%.1f", 1e3 * r.scenario.expect.detection_bound_s);
    }
    if (r.latency_s >= 0.0) std::snprintf(seen, sizeof seen, "%.1f", 1e3 * r.latency_s);
    const char* push = r.push.recovered ? "recovered" : r.push.fall.fallen ? "fell" : "stopped";
    std::snprintf(line, sizeof line, "%-22s %-20s %9s %9s  %-12s %-12s %-9s %s%s%s\n",
                  r.scenario.name.c_str(), fault_kind_name(r.scenario.kind), bound, seen,
                  fault_reaction_name(r.scenario.expect.reaction), fault_reaction_name(r.reaction),
                  push, r.pass() ? "pass" : "FAIL", r.why.empty() ? "" : ": ", r.why.c_str());
    out += line;
    passed += r.pass();
  }
  std::snprintf(line, sizeof line, "fault matrix: %d of %zu scenarios pass\n", passed, rows.size());
  out += line;
  return out;
}

std::string fault_matrix_json(const std::vector<FaultMatrixRow>& rows) {
  JsonReport scenarios = JsonReport::array();
  for (const FaultMatrixRow& r : rows) {
    const FaultObservation& o = r.observed;
    scenarios.push_back({{"name", r.scenario.name},
                         {"fault", fault_kind_name(r.scenario.kind)},
                         {"source", r.scenario.source},
                         {"bound_s", r.scenario.expect.detection_bound_s},
                         {"start_s", o.start_s},
                         {"detected_s", o.detected_s},
                         {"latency_s", r.latency_s},
                         {"degraded_s", o.degraded_s},
                         {"safe_stop_s", o.safe_stop_s},
                         {"expected", fault_reaction_name(r.scenario.expect.reaction)},
                         {"reaction", fault_reaction_name(r.reaction)},
                         {"worst_torque_ratio", o.worst_torque_ratio},
                         {"torques_ok", r.torques_ok},
                         {"must_recover", r.scenario.expect.recovers},
                         {"recovered", r.push.recovered},
                         {"pass", r.pass()}});
  }
  JsonReport report;
  report["scenarios"] = std::move(scenarios);
  std::ostringstream j;
  write_json_report(j, report);
  return j.str();
}

std::vector<std::string> shipped_fault_scenarios() {
  std::vector<std::string> paths;
  const std::filesystem::path dir = std::filesystem::path(hil_faults_dir());
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

int faults_command(const FaultsOptions& o, std::ostream& out, std::ostream& err) {
  constexpr const char* kName = "icub-sil faults";
  try {
    const PushExperiment e =
        o.experiment_path.empty() ? PushExperiment{} : load_push_experiment(o.experiment_path);
    const std::vector<std::string> paths =
        o.scenario_paths.empty() ? shipped_fault_scenarios() : o.scenario_paths;
    std::vector<FaultScenario> scenarios;
    for (const std::string& p : paths) scenarios.push_back(load_fault_scenario(p));
    if (o.list) {
      for (const FaultScenario& s : scenarios) {
        out << s.name << ' ' << fault_kind_name(s.kind) << ' ' << s.source << '\n';
      }
      return 0;
    }
    if (!o.json_path.empty()) check_writable(o.json_path, "JSON report");
    const double push = push_start_s(e);
    std::vector<FaultMatrixRow> rows;
    for (const FaultScenario& s : scenarios) {
      const auto t0 = std::chrono::steady_clock::now();
      rows.push_back(run_fault_scenario(s, e, push));
      if (o.progress) {
        const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - t0;
        err << "[faults] " << rows.size() << "/" << scenarios.size() << " " << s.name << ": "
            << (rows.back().pass() ? "pass" : "FAIL") << " (" << wall.count() << " s)\n";
      }
    }
    out << "fault matrix: the paper's push experiment over CAN (lockstep), push at " << push
        << " s\n"
        << format_fault_matrix(rows);
    if (!o.json_path.empty()) {
      std::ofstream j(o.json_path, std::ios::trunc);
      j << fault_matrix_json(rows);
      if (!j) throw std::runtime_error(o.json_path + ": cannot write the JSON report");
      out << "  JSON: " << o.json_path << '\n';
    }
    return std::all_of(rows.begin(), rows.end(), [](const FaultMatrixRow& r) { return r.pass(); })
               ? 0
               : 1;
  } catch (const std::exception& ex) {
    err << kName << ": error: " << ex.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
