#include "hil/runtime/realtime_runner.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>

#include "control/command.hpp"
#include "hil/runtime/stop_signal.hpp"
#include "model/model.hpp"

namespace icub::hil {

// Logs what passes through a transport (the frame ring never blocks: a full ring drops).
class RealtimeRunner::LoggedTransport final : public firmware_if::CanTransport {
 public:
  LoggedTransport(firmware_if::CanTransport& inner, int interface,
                  TelemetryLogger<RunnerRecord>& logger)
      : inner_(&inner), interface_(interface), logger_(&logger) {}
  [[nodiscard]] int send(std::span<const firmware_if::CanFrame> frames) noexcept override {
    const int n = inner_->send(frames);
    const std::int64_t t = monotonic_now_ns();
    // False: no candump log, or the ring full (TelemetryStats counts it); the loop never waits.
    for (int k = 0; k < n; ++k) (void)logger_->log_frame(t, interface_, frames[k]);
    return n;
  }
  int receive(std::span<firmware_if::CanFrame> out) noexcept override {
    const int n = inner_->receive(out);
    const std::int64_t t = monotonic_now_ns();
    for (int k = 0; k < n; ++k) (void)logger_->log_frame(t, interface_, out[k]);  // as in send()
    return n;
  }
  firmware_if::TransportStatus status() const noexcept override { return inner_->status(); }
  std::int64_t receive_clock_ns() const noexcept override { return inner_->receive_clock_ns(); }

 private:
  firmware_if::CanTransport* inner_;
  int interface_;
  TelemetryLogger<RunnerRecord>* logger_;
};

void csv_node_state(std::ostream& o, std::uint8_t node_state) {
  o << node_state_name(static_cast<NodeState>(node_state));
}
void csv_phase(std::ostream& o, std::uint8_t phase) {
  o << control::phase_name(static_cast<control::Phase>(phase));
}

std::string runner_csv_header() { return csv_header<RunnerRecord>(); }

namespace {

void format_record(std::ostream& csv, const RunnerRecord& r, std::ostream* progress,
                   double& next_progress_s) {
  CsvStreamWriter row(csv);
  visit_columns(row, r);
  char buf[160];
  if (progress != nullptr && r.time_s >= next_progress_s) {
    std::snprintf(buf, sizeof buf, "[runner] t %7.3f s  %-11s  %-17s  cycle %6.1f us\n", r.time_s,
                  node_state_name(static_cast<NodeState>(r.node_state)),
                  control::phase_name(static_cast<control::Phase>(r.phase)),
                  1e-3 * static_cast<double>(r.cycle_ns));
    *progress << buf << std::flush;
    next_progress_s = std::floor(r.time_s) + 1.0;
  }
}

}  // namespace

RealtimeRunner::RealtimeRunner(const RunnerConfig& config,
                               const std::vector<std::string>& interfaces)
    : config_(config) {
  if (config_.period_ns <= 0) throw std::invalid_argument("runner: period_ns must be positive");
  if (!(config_.time_scale >= 1.0 && config_.time_scale <= 1000.0)) {
    throw std::invalid_argument("runner: time_scale must be in [1, 1000], got " +
                                std::to_string(config_.time_scale));
  }
  if (config_.csv_every < 1) throw std::invalid_argument("runner: csv_every must be at least 1");
  if (config_.overrun.hard_deadline_ns >= config_.period_ns) {
    throw std::invalid_argument("runner.overrun.hard_deadline_ns: expected less than the period (" +
                                std::to_string(config_.period_ns) + " ns), got " +
                                std::to_string(config_.overrun.hard_deadline_ns));
  }
  TelemetryLoggerConfig t;
  t.csv_path = config_.csv_path;
  // Progress lines come from the logger thread as it formats the records; without a CSV the
  // records go to /dev/null.
  if (t.csv_path.empty() && config_.progress != nullptr) t.csv_path = "/dev/null";
  t.csv_header = runner_csv_header();
  t.candump_path = config_.candump_path;
  t.interfaces = interfaces;
  t.candump_offset_ns = 0;  // CLOCK_MONOTONIC stamps as they are
  auto next_progress_s = std::make_shared<double>(0.0);
  std::ostream* progress = config_.progress;
  logger_ = std::make_unique<TelemetryLogger<RunnerRecord>>(
      t, [progress, next_progress_s](std::ostream& csv, const RunnerRecord& r) {
        format_record(csv, r, progress, *next_progress_s);
      });
}

RealtimeRunner::~RealtimeRunner() = default;

firmware_if::CanTransport* RealtimeRunner::wrap(firmware_if::CanTransport& inner, int interface) {
  transports_.push_back(std::make_unique<LoggedTransport>(inner, interface, *logger_));
  return transports_.back().get();
}

void RealtimeRunner::request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }

void RealtimeRunner::log_period(const ControllerNode& node, double now_s, std::int64_t cycle_ns,
                                std::int64_t lateness_ns) noexcept {
  if (period_index_++ % config_.csv_every != 0) return;
  RunnerRecord r;
  r.time_s = now_s;
  r.node_state = static_cast<std::uint8_t>(node.state());
  const control::Command& c = node.command();
  r.phase = static_cast<std::uint8_t>(c.phase);
  r.faults = c.faults;
  r.cycle_ns = cycle_ns;
  r.read_ns = node.phases().read_ns;
  r.update_ns = node.phases().update_ns;
  r.write_ns = node.phases().write_ns;
  r.lateness_ns = lateness_ns;
  const control::EstimatedState& e = node.controller().estimate();
  for (int k = 0; k < 3; ++k) r.com_W[k] = node.controller().data().p_WCom[k];
  r.icp_W = {e.icp_W.x(), e.icp_W.y()};
  for (int j = 0; j < model::kNumJoints; ++j) r.tau_Nm[j] = c.tau_Nm[j];
  (void)logger_->log_state(r);  // false: no CSV, or the ring full (TelemetryStats counts it)
}

RunnerReport RealtimeRunner::run(ControllerNode& node) {
  RunnerReport report;
  if (config_.handle_signals) install_stop_handlers();
  node.set_phase_clock(&monotonic_now_ns);
  node.set_supported(config_.supported);
  logger_->start();  // before the real-time set-up: the logger thread stays SCHED_OTHER
  report.realtime = apply_realtime(config_.realtime);  // throws when required and refused

  // The wall-clock grid; the controller's clock counts periods of period_ns.
  const std::int64_t wall_period_ns =
      std::llround(static_cast<double>(config_.period_ns) * config_.time_scale);
  OverrunConfig overrun = config_.overrun;
  if (overrun.hard_deadline_ns > 0) {
    overrun.hard_deadline_ns =
        std::llround(static_cast<double>(overrun.hard_deadline_ns) * config_.time_scale);
  }
  PeriodicSchedule schedule(wall_period_ns, overrun);
  const std::int64_t start_ns =
      config_.start_ns > 0 ? config_.start_ns : monotonic_now_ns() + 10'000'000;
  schedule.start(start_ns);
  bool stop_sent = false;
  std::int64_t release_ns = start_ns;
  std::int64_t lateness_ns = 0;
  auto controller_time_s = [&](std::int64_t release) {
    return static_cast<double>((release - start_ns) / wall_period_ns * config_.period_ns) * 1e-9;
  };
  for (;;) {
    const double now_s = controller_time_s(release_ns);
    const bool want_stop = stop_.load(std::memory_order_relaxed) ||
                           (config_.handle_signals && stop_requested()) || schedule.faulted() ||
                           (config_.duration_s > 0.0 && now_s >= config_.duration_s);
    if (want_stop && !stop_sent) {
      node.request_stop();
      stop_sent = true;
    }
    if (config_.hook != nullptr) config_.hook->before_cycle(node, now_s);
    const std::int64_t t0 = monotonic_now_ns();
    const NodeState s = node.cycle(now_s);
    const std::int64_t t1 = monotonic_now_ns();
    if (config_.hook != nullptr) config_.hook->after_cycle(node, now_s);
    log_period(node, now_s, t1 - t0, lateness_ns);
    if (s == NodeState::kStopped || s == NodeState::kFailed) break;
    if (s == NodeState::kStopping && !config_.supported &&
        now_s - node.state_since_s() >= config_.exit_holding_after_s) {
      break;  // the boards hold position on their own
    }
    const ReleaseDecision d = schedule.wait_next();
    release_ns = d.release_ns;
    lateness_ns = monotonic_now_ns() - release_ns;
  }

  report.schedule = schedule.counters();
  report.schedule_fault = schedule.releases().fault();
  report.worst_wakeup_latency_ns = schedule.worst_wakeup_latency_ns();
  report.final_state = node.state();
  report.stop_cause = node.stop_cause();
  report.stop_signal = config_.handle_signals ? stop_signal() : 0;
  report.ran_s = controller_time_s(release_ns);
  report.periods = period_index_;
  if (node.state() == NodeState::kFailed || node.stop_cause() == StopCause::kStartupFault ||
      node.interface().shutdown_unheld_joints() != 0) {
    report.error = node.error();
  }
  report.telemetry = logger_->stop();
  return report;
}

void print_runner_report(std::ostream& out, const RunnerReport& r) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "runner: %.3f s, %lld periods; final state %s, stop cause %s%s\n"
      "  schedule: %lld overruns, %lld missed periods, %lld deadline misses, worst "
      "lateness %.1f us, worst wake-up latency %.1f us, worst cycle %.1f us%s%s\n"
      "  telemetry: %llu states (%llu dropped), %llu frames (%llu dropped)%s%s\n",
      r.ran_s, static_cast<long long>(r.periods), node_state_name(r.final_state),
      stop_cause_name(r.stop_cause),
      r.stop_signal != 0 ? (" (signal " + std::to_string(r.stop_signal) + ")").c_str() : "",
      static_cast<long long>(r.schedule.overruns),
      static_cast<long long>(r.schedule.missed_periods),
      static_cast<long long>(r.schedule.deadline_misses),
      1e-3 * static_cast<double>(r.schedule.worst_lateness_ns),
      1e-3 * static_cast<double>(r.worst_wakeup_latency_ns),
      1e-3 * static_cast<double>(r.schedule.worst_tick_ns),
      r.schedule_fault != ScheduleFault::kNone ? "; FAULT: " : "",
      r.schedule_fault != ScheduleFault::kNone ? describe(r.schedule_fault) : "",
      static_cast<unsigned long long>(r.telemetry.states_written),
      static_cast<unsigned long long>(r.telemetry.states_dropped),
      static_cast<unsigned long long>(r.telemetry.frames_written),
      static_cast<unsigned long long>(r.telemetry.frames_dropped),
      r.telemetry.error.empty() ? "" : "; ", r.telemetry.error.c_str());
  out << buf;
  if (!r.error.empty()) out << "  error: " << r.error << '\n';
}

}  // namespace icub::hil
