#include "hil/experiments/fault_matrix.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "hil/experiments/push_runner.hpp"
#include "hil/experiments/run_files.hpp"
#include "hil/runtime/json_report.hpp"

namespace icub::hil {
namespace {

using control::Phase;

constexpr double kEps = 1e-9;
constexpr double kNever = std::numeric_limits<double>::infinity();
constexpr double kAfterFall_s = 0.5;  // nothing more to see this long after a fall
constexpr double kLongestRun_s = 300.0;

// The heel strike and its bounce (30 ms later) can saturate or spike the landing foot's F/T for a
// frame or two, and the controller rightly degrades for them: degradation this close to the
// touchdown is the landing's, not the fault's, unless the fault is on an F/T.
constexpr double kLandingWindow_s = 0.05;

bool any_fault(const FaultScenario& s, bool (*pred)(FaultKind)) noexcept {
  if (pred(s.kind)) return true;
  for (const FaultSpec& f : s.also) {
    if (pred(f.kind)) return true;
  }
  return false;
}
bool is_ft_fault(FaultKind k) noexcept {
  return k == FaultKind::kFtSpike || k == FaultKind::kFtLoss;
}
bool is_imu_loss(FaultKind k) noexcept { return k == FaultKind::kImuLoss; }
bool is_random_corruption(FaultKind k) noexcept {
  return k == FaultKind::kCorruptPayload || k == FaultKind::kWrongDlc;
}

// The fault-injecting transports' seed: the scenario's frame fault's (at most one), else the
// first fault's.
std::uint64_t fault_seed(const FaultScenario& s) noexcept {
  for (const FaultSpec& f : s.also) {
    if (is_frame_fault_kind(f.kind)) return f.parameters.seed;
  }
  return s.parameters.seed;
}

// The period hook of a matrix run: every fault's injector, and the truth at each fault's onset and
// at the safe stop (for the capturability analysis). noexcept, no heap after construction.
class MatrixHook final : public PeriodHook {
 public:
  explicit MatrixHook(std::size_t faults)
      : injectors_(faults, nullptr), onset_(faults), truth_(std::make_unique<Truth>()) {}
  void set(std::size_t k, FaultInjector* injector) { injectors_[k] = injector; }

  void before_period(CanLoop& loop, double t_s) noexcept override {
    for (FaultInjector* i : injectors_) {
      if (i != nullptr) i->before_period(loop, t_s);
    }
  }
  void after_period(CanLoop& loop, double t_s) noexcept override {
    for (FaultInjector* i : injectors_) {
      if (i != nullptr) i->after_period(loop, t_s);
    }
    const control::Command& c = loop.node().command();
    const double now = loop.sim().state().time_s;
    if (c.phase == Phase::kStep && phase_ != Phase::kStep) step_start_s_ = now;
    phase_ = c.phase;
    for (std::size_t k = 0; k < injectors_.size(); ++k) {
      if (injectors_[k] != nullptr && onset_[k].t_s < 0.0 &&
          injectors_[k]->observation().start_s >= 0.0) {
        take(loop, now, onset_[k]);
      }
    }
    if (stop_.t_s < 0.0 && c.phase == Phase::kSafeStop) take(loop, now, stop_);
  }

  const SupportState& onset(std::size_t k) const noexcept { return onset_[k]; }
  const SupportState& stop() const noexcept { return stop_; }

 private:
  void take(CanLoop& loop, double now, SupportState& out) noexcept {
    const sim::Simulator& sim = loop.sim();
    update_truth(sim, *truth_);
    std::array<bool, 2> touching{};
    for (int k = 0; k < sim::kNumContacts; ++k) {
      touching[static_cast<std::size_t>(k / 4)] =
          touching[static_cast<std::size_t>(k / 4)] ||
          sim.state().contacts[static_cast<std::size_t>(k)].in_contact;
    }
    out = support_state(*truth_, touching, sim.model().total_mass_kg, now);
    out.stepping = phase_ == Phase::kStep;
    out.step_elapsed_s = out.stepping ? now - step_start_s_ : 0.0;
  }

  std::vector<FaultInjector*> injectors_;  // per fault; nullptr: not in this run
  std::vector<SupportState> onset_;
  SupportState stop_;
  std::unique_ptr<Truth> truth_;
  Phase phase_ = Phase::kStartup;
  double step_start_s_ = -1.0;
};

// A run of the scenario with the faults whose start is finite (absolute simulated s).
struct ScenarioRun {
  std::unique_ptr<CanPushRunner> runner;
  std::vector<std::unique_ptr<FaultInjector>> injectors;
  std::unique_ptr<MatrixHook> hook;

  ScenarioRun(const FaultScenario& s, const PushExperiment& e, const std::vector<double>& starts) {
    PushLoopOptions o;
    o.fault_ports = true;
    o.fault_seed = fault_seed(s);
    runner = std::make_unique<CanPushRunner>(e, o);
    CanLoop& loop = runner->loop();
    const double period = loop.controller().config().period_s;
    hook = std::make_unique<MatrixHook>(starts.size());
    injectors.resize(starts.size());
    for (std::size_t k = 0; k < starts.size(); ++k) {
      if (!std::isfinite(starts[k])) continue;
      injectors[k] =
          std::make_unique<FaultInjector>(single_fault(s, k), std::max(starts[k], 0.0), period);
      injectors[k]->attach(loop);  // sets itself as the hook: replaced below
      hook->set(k, injectors[k].get());
    }
    loop.set_period_hook(hook.get());
  }
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun& operator=(const ScenarioRun&) = delete;
  ~ScenarioRun() { runner->loop().set_period_hook(nullptr); }

  // The set-up and the push, to the push's judgement (or a fall or safe stop, plus 0.5 s).
  const PushResult& set_up_and_push(const PushExperiment& e) {
    (void)runner->run_setup(nullptr, nullptr);  // a failed set-up: no push, run_push says so
    (void)runner->run_push(runner->default_impulse_Ns(), e.pushes[0].direction_xy, nullptr,
                           nullptr);
    return runner->result();
  }
};

double anchor_of(const FaultAnchors& a, FaultClock clock) noexcept {
  switch (clock) {
    case FaultClock::kRun:
      return 0.0;
    case FaultClock::kPush:
      return a.push_s;
    case FaultClock::kTrigger:
      return a.trigger_s;
    case FaultClock::kTouchdown:
      return a.touchdown_s;
  }
  return -1.0;
}

FaultAnchors anchors_of(const PushResult& r) noexcept {
  FaultAnchors a;
  a.push_s = r.push_applied ? r.push_start_s : -1.0;
  a.trigger_s = r.triggered ? r.trigger_s : -1.0;
  a.touchdown_s = r.touched_down ? r.touchdown_s : -1.0;
  return a;
}

// Each fault's start, absolute s (kNever: its event never came). The events of a clock come from
// a run with the faults of the earlier clocks: the same run, bit for bit, up to the event.
std::vector<double> resolve_starts(const FaultScenario& s, const PushExperiment& e,
                                   const FaultAnchors& fault_free) {
  const std::size_t n = fault_count(s);
  std::vector<double> starts(n, std::numeric_limits<double>::quiet_NaN());
  FaultAnchors a = fault_free;
  bool current = true;  // a is the run with the faults resolved so far
  for (const FaultClock clock :
       {FaultClock::kRun, FaultClock::kPush, FaultClock::kTrigger, FaultClock::kTouchdown}) {
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) any = any || single_fault(s, k).when.from == clock;
    if (!any) continue;
    if (clock != FaultClock::kRun && !current) {
      ScenarioRun pre(s, e, starts);
      a = anchors_of(pre.set_up_and_push(e));
      current = true;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const FaultWhen w = single_fault(s, k).when;
      if (w.from != clock) continue;
      const double at = anchor_of(a, clock);
      starts[k] = at < 0.0 ? kNever : at + w.start_s;
    }
    current = false;
  }
  return starts;
}

FaultReaction reaction_seen(const FaultScenario& s, const FaultObservation& o,
                            const PushResult& push) noexcept {
  if (o.safe_stop_s >= 0.0) return FaultReaction::kSafeStop;
  const bool ft_fault = any_fault(s, is_ft_fault);
  const int n = std::min(o.degraded_count, static_cast<int>(o.degraded_at_s.size()));
  for (int k = 0; k < n; ++k) {
    const double t = o.degraded_at_s[static_cast<std::size_t>(k)];
    const bool landing =
        push.touched_down && std::abs(t - push.touchdown_s) <= kLandingWindow_s + kEps;
    if (ft_fault || !landing) return FaultReaction::kDegrade;
  }
  return FaultReaction::kRideThrough;
}

// The observation of the fault that started first (it saw every tick the others saw).
const FaultObservation& earliest(const FaultMatrixRow& r) noexcept {
  const FaultObservation* best = &r.observed;
  for (const FaultObservation& o : r.observed_all) {
    if (o.start_s >= 0.0 && (best->start_s < 0.0 || o.start_s < best->start_s)) best = &o;
  }
  return *best;
}

void judge_detection(FaultMatrixRow& r, const std::function<void(const std::string&)>& fail) {
  r.detected_ok = true;
  r.latency_all_s.assign(r.observed_all.size(), -1.0);
  for (std::size_t k = 0; k < r.observed_all.size(); ++k) {
    const FaultScenario f = single_fault(r.scenario, k);
    const FaultObservation& o = r.observed_all[k];
    const std::string who =
        r.observed_all.size() > 1
            ? std::string(fault_kind_name(f.kind)) + " (fault " + std::to_string(k + 1) + "): "
            : std::string();
    if (o.start_s < 0.0) fail(who + "the fault never started (the run ended first)");
    const double latency =
        o.detected_s >= 0.0 && o.first_hit_s >= 0.0 ? o.detected_s - o.first_hit_s : -1.0;
    r.latency_all_s[k] = latency;
    const double bound = f.expect.detection_bound_s;
    bool ok = bound < 0.0 || (o.detected_s >= 0.0 && latency <= bound + kEps);
    // Not every hit frame is detectable (a flip in a low bit, a DLC another valid length of the
    // same message): the bound is that every rejection falls in the period of its frame.
    if (is_random_corruption(f.kind)) ok = o.detected_s >= 0.0 && o.detections_in_the_hit_period;
    if (!ok) {
      char b[160];
      std::snprintf(b, sizeof b, "detected %s (bound %.1f ms)",
                    o.detected_s < 0.0 ? "never" : (std::to_string(1e3 * latency) + " ms").c_str(),
                    1e3 * bound);
      fail(who + b);
    }
    r.detected_ok = r.detected_ok && ok;
  }
  r.latency_s = r.latency_all_s.empty() ? -1.0 : r.latency_all_s[0];
}

void judge_reaction(FaultMatrixRow& r, const control::ControllerConfig& c,
                    const std::function<void(const std::string&)>& fail) {
  const FaultScenario& s = r.scenario;
  const FaultObservation& o = earliest(r);
  r.reaction = reaction_seen(s, o, r.push);
  r.reaction_ok = r.reaction == s.expect.reaction;
  double detected = -1.0;  // the first detection of any fault
  for (const FaultObservation& f : r.observed_all) {
    if (f.detected_s >= 0.0 && (detected < 0.0 || f.detected_s < detected)) detected = f.detected_s;
  }
  if (r.reaction_ok && r.reaction == FaultReaction::kSafeStop && detected >= 0.0) {
    // The controller rides a bad source through for max_invalid_input_ticks, then stops.
    const double allowance = (c.safety.max_invalid_input_ticks + 1) * c.period_s;
    if (o.safe_stop_s - detected > allowance + kEps) {
      r.reaction_ok = false;
      fail("safe stop " + std::to_string(1e3 * (o.safe_stop_s - detected)) +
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
}

std::string bound_text(const CaptureBound& b) {
  if (!b.valid) return "-";
  char t[64];
  std::snprintf(t, sizeof t, "%+.0f mm %+.2f N s", 1e3 * b.outside_m, b.outside_Ns);
  return t;
}

void judge_outcome(FaultMatrixRow& r, const std::function<void(const std::string&)>& fail) {
  const FaultOutcome expected = r.scenario.expect.outcome;
  switch (expected) {
    case FaultOutcome::kStanding:
      r.outcome_ok = r.outcome == SeenOutcome::kStanding;
      break;
    case FaultOutcome::kCrane:
      r.outcome_ok = true;  // a fall is expected; standing is no failure
      break;
    case FaultOutcome::kNotCapturable:
      r.outcome_ok = r.outcome == SeenOutcome::kStanding || !r.capture.capturable;
      break;
  }
  if (r.outcome == SeenOutcome::kDiverged) r.outcome_ok = false;
  if (r.outcome_ok) return;
  char b[320];
  std::snprintf(b, sizeof b, "outcome %s at %.3f s, expected %s (%s %s: %s beyond, at %.3f s)",
                seen_outcome_name(r.outcome), r.outcome_s, fault_outcome_name(expected),
                r.capture.capturable ? "capturable on" : "not capturable on", r.capture.support,
                bound_text(r.capture).c_str(), r.capture.at_s);
  fail(b);
}

void judge(FaultMatrixRow& r, const control::ControllerConfig& c, double settle_s) {
  std::string why;
  const std::function<void(const std::string&)> fail = [&why](const std::string& what) {
    why += (why.empty() ? "" : "; ") + what;
  };
  judge_detection(r, fail);
  judge_reaction(r, c, fail);
  r.torques_ok = true;
  for (const FaultObservation& o : r.observed_all) r.torques_ok = r.torques_ok && o.torques_ok;
  if (!r.torques_ok) fail("a torque command was non-finite or beyond its limit");
  // Recovered, judged when the row is (at least settle_s after the last touchdown: the row runs
  // judge_after_s past the push's end and every onset).
  RecoveryEvidence ev = recovery_evidence(r.push, false);
  ev.judged_at_s = r.judged_at_s;
  ev.standing = r.standing.standing;
  const std::uint32_t failures = recovery_failures(ev, settle_s);
  r.push_recovery_failures = failures;
  r.push_recovered = failures == 0;
  r.recovery_ok = !r.scenario.expect.recovers || r.push_recovered;
  if (!r.recovery_ok) {
    fail("the push was not recovered (" + recovery_failure_names(failures) + ")");
  }
  judge_outcome(r, fail);
  r.why = why;
}

// The capturability analysis: at the safe stop (the hold), else at the latest onset (the
// controller balancing; stepping unless the IMU is lost).
CaptureBound analyse(const FaultMatrixRow& row, const MatrixHook& hook,
                     const control::ControllerConfig& c, const PushExperiment& e) {
  const PushResult& r = row.push;
  const double n = std::hypot(e.pushes[0].direction_xy[0], e.pushes[0].direction_xy[1]);
  const Eigen::Vector2d d(e.pushes[0].direction_xy[0] / n, e.pushes[0].direction_xy[1] / n);
  auto pending = [&](double t) {
    if (!r.push_applied || t >= r.push_end_s) return 0.0;
    const double left = std::min(r.push_end_s - t, r.push_end_s - r.push_start_s);
    return r.impulse_Ns * left / (r.push_end_s - r.push_start_s);
  };
  if (r.safe_stop_s >= 0.0 && hook.stop().t_s >= 0.0) {
    return capture_bound(hook.stop(), CaptureStrategy::kHold, c, pending(hook.stop().t_s), d);
  }
  // The fault that struck last, and the truth just after its onset.
  const SupportState* latest = nullptr;
  double latest_start = -1.0;
  for (std::size_t k = 0; k < row.observed_all.size(); ++k) {
    const double start = row.observed_all[k].start_s;
    if (start >= 0.0 && hook.onset(k).t_s >= 0.0 && start > latest_start) {
      latest = &hook.onset(k);
      latest_start = start;
    }
  }
  if (latest == nullptr) return CaptureBound{};
  const CaptureStrategy strategy =
      any_fault(row.scenario, is_imu_loss) ? CaptureStrategy::kBalance : CaptureStrategy::kStep;
  if (r.push_applied && latest_start <= r.push_start_s + kEps) {
    return push_capture_bound(r.impulse_Ns, r.j0_Ns, r.j1_Ns, strategy, latest->mass_kg, r.omega0,
                              latest->t_s);
  }
  return capture_bound(*latest, strategy, c, pending(latest->t_s), d);
}

void classify(FaultMatrixRow& row) {
  const PushResult& r = row.push;
  if (r.diverged_s >= 0.0) {  // a frozen state may look still: it is no outcome of the robot's
    row.outcome = SeenOutcome::kDiverged;
    row.outcome_s = r.diverged_s;
  } else if (row.standing.standing) {
    row.outcome = SeenOutcome::kStanding;
    row.outcome_s = row.standing.standing_since_s;
  } else if (row.capture.valid && !row.capture.capturable) {
    row.outcome = SeenOutcome::kNotCapturable;
    row.outcome_s = r.fall.fallen ? r.fall_time_s : row.judged_at_s;
  } else if (r.fall.fallen) {
    row.outcome = SeenOutcome::kFell;
    row.outcome_s = r.fall_time_s;
  } else {
    row.outcome = SeenOutcome::kNotStanding;
    row.outcome_s = row.judged_at_s;
  }
}

}  // namespace

const char* seen_outcome_name(SeenOutcome o) noexcept {
  switch (o) {
    case SeenOutcome::kStanding:
      return "standing";
    case SeenOutcome::kNotCapturable:
      return "not_capturable";
    case SeenOutcome::kFell:
      return "fell";
    case SeenOutcome::kNotStanding:
      return "not_standing";
    case SeenOutcome::kDiverged:
      return "diverged";
  }
  return "?";
}

double push_start_s(const PushExperiment& e) {
  auto runner = std::make_unique<CanPushRunner>(e);
  if (!runner->run_setup(nullptr, nullptr)) {
    throw std::runtime_error("fault matrix: the experiment's set-up fails without faults");
  }
  return runner->loop().sim().state().time_s;
}

FaultAnchors fault_free_anchors(const PushExperiment& e) {
  auto runner = std::make_unique<CanPushRunner>(e);
  if (!runner->run_setup(nullptr, nullptr)) {
    throw std::runtime_error("fault matrix: the experiment's set-up fails without faults");
  }
  return anchors_of(
      runner->run_push(runner->default_impulse_Ns(), e.pushes[0].direction_xy, nullptr, nullptr));
}

FaultMatrixRow run_fault_scenario(const FaultScenario& s, const PushExperiment& e,
                                  const FaultAnchors& anchors) {
  FaultMatrixRow row;
  row.scenario = s;
  const std::vector<double> starts = resolve_starts(s, e, anchors);
  ScenarioRun run(s, e, starts);
  CanPushRunner& runner = *run.runner;
  const double period = runner.loop().controller().config().period_s;
  run.set_up_and_push(e);
  // Judged judge_after_s past the latest of the onsets, the safe stop and the push's end.
  auto judge_at = [&]() {
    const PushResult& r = runner.result();
    double latest = r.push_applied ? r.push_end_s : 0.0;
    for (std::size_t k = 0; k < starts.size(); ++k) {
      const double on = run.injectors[k] ? run.injectors[k]->observation().start_s : -1.0;
      latest = std::max(latest, on >= 0.0 ? on : (std::isfinite(starts[k]) ? starts[k] : 0.0));
    }
    latest = std::max(latest, r.safe_stop_s);
    return std::min(latest + s.expect.judge_after_s, kLongestRun_s);
  };
  auto now = [&]() { return runner.loop().sim().state().time_s; };
  for (double end = judge_at(); now() + 0.5 * period < end; end = judge_at()) {
    runner.run_on(end, nullptr, nullptr);
    const PushResult& r = runner.result();
    if (r.diverged_s >= 0.0 || (r.fall.fallen && now() + kEps >= r.fall_time_s + kAfterFall_s)) {
      break;
    }
  }
  row.push = runner.result();
  row.judged_at_s = now();
  row.standing = runner.standing().status();
  for (std::size_t k = 0; k < starts.size(); ++k) {
    row.observed_all.push_back(run.injectors[k] ? run.injectors[k]->observation()
                                                : FaultObservation{});
  }
  row.observed = row.observed_all.front();
  const control::ControllerConfig& c = runner.loop().controller().config();
  row.capture = analyse(row, *run.hook, c, e);
  classify(row);
  judge(row, c, e.settle_s);
  return row;
}

std::string format_fault_matrix(const std::vector<FaultMatrixRow>& rows) {
  std::string out;
  char line[1024];
  const char* head = "%-32s %-22s %8s %8s  %-12s %-12s %-13s %-14s %-14s %8s %8s  %-20s %s\n";
  std::snprintf(line, sizeof line, head, "scenario", "fault", "bound ms", "seen ms", "expected",
                "reaction", "push", "exp. outcome", "outcome", "at s", "judged s",
                "ICP beyond reach", "result");
  out += line;
  int passed = 0;
  for (const FaultMatrixRow& r : rows) {
    char bound[16] = "-", seen[16] = "-", at[16] = "-", judged[16] = "-";
    if (r.scenario.expect.detection_bound_s >= 0.0) {
      std::snprintf(bound, sizeof bound, "%.1f", 1e3 * r.scenario.expect.detection_bound_s);
    }
    if (r.latency_s >= 0.0) std::snprintf(seen, sizeof seen, "%.1f", 1e3 * r.latency_s);
    if (r.outcome_s >= 0.0) std::snprintf(at, sizeof at, "%.3f", r.outcome_s);
    if (r.judged_at_s >= 0.0) std::snprintf(judged, sizeof judged, "%.3f", r.judged_at_s);
    std::string fault = fault_kind_name(r.scenario.kind);
    if (!r.scenario.also.empty()) fault += " +" + std::to_string(r.scenario.also.size());
    const char* push = r.push_recovered            ? "recovered"
                       : r.push.fall.fallen        ? "fell"
                       : r.push.safe_stop_s >= 0.0 ? "stopped"
                       : !r.push.push_applied      ? "not pushed"
                                                   : "not recovered";
    std::snprintf(
        line, sizeof line, head, r.scenario.name.c_str(), fault.c_str(), bound, seen,
        fault_reaction_name(r.scenario.expect.reaction), fault_reaction_name(r.reaction), push,
        fault_outcome_name(r.scenario.expect.outcome), seen_outcome_name(r.outcome), at, judged,
        bound_text(r.capture).c_str(),
        (std::string(r.pass() ? "pass" : "FAIL") + (r.why.empty() ? "" : ": ") + r.why).c_str());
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
    JsonReport faults = JsonReport::array();
    for (std::size_t k = 0; k < fault_count(r.scenario); ++k) {
      const FaultScenario f = single_fault(r.scenario, k);
      const FaultObservation& fo = k < r.observed_all.size() ? r.observed_all[k] : o;
      faults.push_back({{"fault", fault_kind_name(f.kind)},
                        {"from", fault_clock_name(f.when.from)},
                        {"bound_s", f.expect.detection_bound_s},
                        {"start_s", fo.start_s},
                        {"detected_s", fo.detected_s},
                        {"latency_s", k < r.latency_all_s.size() ? r.latency_all_s[k] : -1.0}});
    }
    const CaptureBound& cb = r.capture;
    scenarios.push_back({{"name", r.scenario.name},
                         {"fault", fault_kind_name(r.scenario.kind)},
                         {"source", r.scenario.source},
                         {"bound_s", r.scenario.expect.detection_bound_s},
                         {"start_s", o.start_s},
                         {"detected_s", o.detected_s},
                         {"latency_s", r.latency_s},
                         {"faults", std::move(faults)},
                         {"degraded_s", o.degraded_s},
                         {"safe_stop_s", o.safe_stop_s},
                         {"expected", fault_reaction_name(r.scenario.expect.reaction)},
                         {"reaction", fault_reaction_name(r.reaction)},
                         {"worst_torque_ratio", o.worst_torque_ratio},
                         {"torques_ok", r.torques_ok},
                         {"must_recover", r.scenario.expect.recovers},
                         {"recovered", r.push_recovered},
                         {"recovery_failures", recovery_failure_names(r.push_recovery_failures)},
                         {"expected_outcome", fault_outcome_name(r.scenario.expect.outcome)},
                         {"outcome", seen_outcome_name(r.outcome)},
                         {"outcome_s", r.outcome_s},
                         {"judged_at_s", r.judged_at_s},
                         {"judge_after_s", r.scenario.expect.judge_after_s},
                         {"standing", sim::describe_standing(r.standing)},
                         {"fall_s", r.push.fall.fallen ? r.push.fall_time_s : -1.0},
                         {"capture",
                          {{"valid", cb.valid},
                           {"capturable", cb.capturable},
                           {"at_s", cb.at_s},
                           {"strategy", capture_strategy_name(cb.strategy)},
                           {"support", cb.support},
                           {"outside_m", cb.outside_m},
                           {"outside_Ns", cb.outside_Ns}}},
                         {"outcome_ok", r.outcome_ok},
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
    const FaultAnchors anchors = fault_free_anchors(e);
    std::vector<FaultMatrixRow> rows;
    for (const FaultScenario& s : scenarios) {
      const auto t0 = std::chrono::steady_clock::now();
      rows.push_back(run_fault_scenario(s, e, anchors));
      if (o.progress) {
        const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - t0;
        err << "[faults] " << rows.size() << "/" << scenarios.size() << " " << s.name << ": "
            << (rows.back().pass() ? "pass" : "FAIL") << " (" << wall.count() << " s)\n";
      }
    }
    out << "fault matrix: the paper's push experiment over CAN (lockstep), push at "
        << anchors.push_s << " s, trigger at " << anchors.trigger_s << " s, touchdown at "
        << anchors.touchdown_s << " s (without faults)\n"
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
