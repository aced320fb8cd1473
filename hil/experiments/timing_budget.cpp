#include "hil/experiments/timing_budget.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>

#include "firmware_if/protocol.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/runtime/json_report.hpp"
#include "hil/runtime/periodic_schedule.hpp"

namespace icub::hil {
namespace {

constexpr std::uint16_t kSetpointId =
    firmware_if::make_can_id(firmware_if::MessageClass::kPeriodicMotorControl,
                             firmware_if::kHostAddress, firmware_if::kTypeTorqueSetpoints);

constexpr std::size_t idx(TimingSeries s) noexcept { return static_cast<std::size_t>(s); }

// The series a tick phase's end closes (kBegin closes none).
constexpr TimingSeries kPhaseSeries[control::kNumTickPhases] = {
    TimingSeries::kUpdate,   TimingSeries::kEstimation, TimingSeries::kStepping,
    TimingSeries::kDynamics, TimingSeries::kQp,         TimingSeries::kTorques,
    TimingSeries::kSafety};

}  // namespace

const char* timing_series_name(TimingSeries s) noexcept {
  switch (s) {
    case TimingSeries::kRead:
      return "read";
    case TimingSeries::kEstimation:
      return "estimation";
    case TimingSeries::kStepping:
      return "stepping";
    case TimingSeries::kDynamics:
      return "dynamics";
    case TimingSeries::kQp:
      return "qp";
    case TimingSeries::kTorques:
      return "torques";
    case TimingSeries::kSafety:
      return "safety";
    case TimingSeries::kUpdate:
      return "update";
    case TimingSeries::kWrite:
      return "write";
    case TimingSeries::kCycle:
      return "host_cycle";
    case TimingSeries::kSetpointWire:
      return "setpoint_wire";
    case TimingSeries::kLatency:
      return "latency";
  }
  return "?";
}

// --- TimingRecorder ---------------------------------------------------------------------------

TimingRecorder::TimingRecorder(CanLoop& loop, std::size_t capacity, Clock clock)
    : loop_(loop),
      clock_(clock),
      base_period_(loop.cycles()),
      period_ns_(loop.period_ns()),
      read_at_ns_(loop.read_at_ns()),
      wire_(capacity),
      taps_(static_cast<std::size_t>(loop.num_buses())) {
  // Touched now, so that no page fault of this storage lands in a timed phase.
  ticks_.resize(capacity);
  ticks_.clear();
  const firmware_if::Topology& topology = loop.node().interface().topology();
  for (const firmware_if::BusConfig& b : topology.buses) {
    for (const firmware_if::BoardConfig& c : b.boards) {
      if (c.kind == firmware_if::BoardKind::kJoint) {
        ++setpoint_buses_expected_;
        break;
      }
    }
  }
  for (int b = 0; b < loop.num_buses(); ++b) {
    BusTap& tap = taps_[static_cast<std::size_t>(b)];
    tap.recorder = this;
    firmware_if::VirtualBus& bus = loop.bus(b);
    for (int n = 0; n < bus.num_nodes(); ++n) {
      if (bus.node_name(n) == "host") {
        tap.host_node = n;
        break;
      }
    }
    bus.set_observer(&tap);
  }
  loop.controller().set_tick_observer(this);
  loop.node().set_phase_clock(clock);
}

TimingRecorder::~TimingRecorder() {
  loop_.controller().set_tick_observer(nullptr);
  loop_.node().set_phase_clock(nullptr);
  for (int b = 0; b < loop_.num_buses(); ++b) loop_.bus(b).set_observer(nullptr);
}

void TimingRecorder::BusTap::on_frame(const firmware_if::CanFrame& frame, int sender,
                                      std::int64_t start_ns, std::int64_t end_ns) noexcept {
  TimingRecorder& r = *recorder;
  const std::int64_t k = start_ns / r.period_ns_;
  const std::int64_t i = k - r.base_period_;
  if (i < 0 || i >= static_cast<std::int64_t>(r.wire_.size())) return;
  PeriodWire& w = r.wire_[static_cast<std::size_t>(i)];
  const std::int64_t end_offset = end_ns - k * r.period_ns_;
  if (sender == host_node) {
    if (frame.id == kSetpointId) {
      w.setpoint_end_ns = std::max(w.setpoint_end_ns, end_offset);
      ++w.setpoint_buses;  // one setpoint frame per bus and period
    }
  } else {
    w.feedback_end_ns = std::max(w.feedback_end_ns, end_offset);
  }
}

void TimingRecorder::take_node_phases() noexcept {
  if (!open_) return;
  open_ = false;
  TickTiming& t = ticks_.back();
  const CyclePhases& p = loop_.node().phases();
  t.ns[idx(TimingSeries::kRead)] = p.read_ns;
  t.ns[idx(TimingSeries::kUpdate)] = p.update_ns;
  t.ns[idx(TimingSeries::kWrite)] = p.write_ns;
  t.ns[idx(TimingSeries::kCycle)] = p.read_ns + p.update_ns + p.write_ns;
}

void TimingRecorder::mark(control::TickPhase phase) noexcept {
  if (phase == control::TickPhase::kBegin) {
    // The previous tick's write is done: its node phases are final.
    take_node_phases();
    if (ticks_.size() == ticks_.capacity()) {
      ++dropped_;
      last_mark_ = -1;
      return;
    }
    ticks_.emplace_back();
    ticks_.back().period = loop_.cycles();
    open_ = true;
    last_mark_ = 0;
    marks_[0] = clock_ != nullptr ? clock_() : 0;  // after the bookkeeping
    return;
  }
  const std::int64_t now = clock_ != nullptr ? clock_() : 0;
  const int p = static_cast<int>(phase);
  if (last_mark_ < 0) return;  // a dropped tick
  TickTiming& t = ticks_.back();
  // The time since the last boundary seen goes to this phase (control/tick_phases.hpp).
  t.ns[idx(kPhaseSeries[p])] += now - marks_[static_cast<std::size_t>(last_mark_)];
  marks_[static_cast<std::size_t>(p)] = now;
  last_mark_ = p;
  if (phase == control::TickPhase::kEnd) {
    t.phase = loop_.controller().phase();
    last_mark_ = -1;
  }
}

void TimingRecorder::finish() noexcept {
  take_node_phases();
  for (TickTiming& t : ticks_) {
    const std::int64_t i = t.period - base_period_;
    const PeriodWire w = i >= 0 && i < static_cast<std::int64_t>(wire_.size())
                             ? wire_[static_cast<std::size_t>(i)]
                             : PeriodWire{};
    t.setpoint_buses = w.setpoint_buses;
    t.feedback_end_ns = w.feedback_end_ns;
    // Lockstep: the setpoints were queued at the read, the compute took no virtual time.
    const std::int64_t wire = w.setpoint_buses > 0 ? w.setpoint_end_ns - read_at_ns_ : 0;
    const std::int64_t cycle = t.ns[idx(TimingSeries::kCycle)];
    t.ns[idx(TimingSeries::kSetpointWire)] = wire;
    t.ns[idx(TimingSeries::kLatency)] = read_at_ns_ + cycle + wire;
    t.deadline_miss = t.ns[idx(TimingSeries::kLatency)] > period_ns_ ||
                      w.setpoint_buses < setpoint_buses_expected_;
  }
}

// --- One run -----------------------------------------------------------------------------------

TimingRun run_timing(const PushExperiment& e, const TimingRunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  TimingRun run;
  const auto runner = std::make_unique<CanPushRunner>(e);
  CanLoop& loop = runner->loop();
  const double period_s = loop.controller().config().period_s;
  const auto capacity = static_cast<std::size_t>(std::ceil(e.max_duration_s / period_s)) + 16;
  {
    const std::uint64_t cycles_before = loop.node().control_cycles();
    TimingRecorder recorder(loop, capacity,
                            options.clock ? &monotonic_now_ns : TimingRecorder::Clock{nullptr});
    // A failed set-up is run_push()'s to report (no push, the reason in the result).
    (void)runner->run_setup(nullptr, options.progress);
    run.result = runner->run_push(runner->default_impulse_Ns(), e.pushes[0].direction_xy, nullptr,
                                  options.progress);
    recorder.finish();
    run.ticks = recorder.ticks();
    run.dropped_ticks = recorder.dropped_ticks();
    run.setpoint_buses = recorder.setpoint_buses_expected();
    run.control_cycles = loop.node().control_cycles() - cycles_before;
  }
  run.period_ns = loop.period_ns();
  run.read_at_ns = loop.read_at_ns();
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall_start;
  run.wall_s = wall.count();
  return run;
}

// --- Statistics and reports ----------------------------------------------------------------

TimingStats timing_stats(std::vector<std::int64_t>& values, std::int64_t misses) noexcept {
  TimingStats s;
  s.count = static_cast<std::int64_t>(values.size());
  s.misses = misses;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto rank = [&](double q) {
    const auto n = static_cast<double>(values.size());
    const auto r = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n)));
    return values[std::min(r, values.size()) - 1];
  };
  s.p50_ns = rank(0.5);
  s.p99_ns = rank(0.99);
  s.p999_ns = rank(0.999);
  s.max_ns = values.back();
  return s;
}

TimingReport summarise_timing(const std::vector<TimingRun>& runs, const std::string& experiment,
                              bool clock) {
  TimingReport r;
  r.experiment = experiment;
  r.clock = clock;
  r.runs = static_cast<int>(runs.size());
  std::array<std::vector<std::int64_t>, kNumTimingSeries> values;
  std::array<std::int64_t, kNumTimingSeries> misses{};
  std::array<std::vector<std::int64_t>, control::kNumPhases> update_by_phase, cycle_by_phase;
  for (const TimingRun& run : runs) {
    r.period_ns = run.period_ns;
    r.read_at_ns = run.read_at_ns;
    r.setpoint_buses = run.setpoint_buses;
    r.dropped_ticks += run.dropped_ticks;
    TimingReport::Run pr;
    pr.ticks = static_cast<std::int64_t>(run.ticks.size());
    pr.recovered = run.result.recovered;
    pr.trigger_s = run.result.trigger_s;
    pr.touchdown_s = run.result.touchdown_s;
    pr.wall_s = run.wall_s;
    for (const TickTiming& t : run.ticks) {
      const std::int64_t wire = t.ns[idx(TimingSeries::kSetpointWire)];
      const std::int64_t compute_budget = run.period_ns - run.read_at_ns - wire;
      for (int k = 0; k < kNumTimingSeries; ++k) {
        const std::int64_t v = t.ns[static_cast<std::size_t>(k)];
        values[static_cast<std::size_t>(k)].push_back(v);
        std::int64_t limit = compute_budget;
        if (k == static_cast<int>(TimingSeries::kSetpointWire)) {
          limit = run.period_ns - run.read_at_ns;
        }
        if (k == static_cast<int>(TimingSeries::kLatency)) limit = run.period_ns;
        if (v > limit) ++misses[static_cast<std::size_t>(k)];
      }
      if (t.deadline_miss) ++pr.deadline_misses;
      if (t.setpoint_buses < run.setpoint_buses) ++r.missing_setpoints;
      r.feedback_end_max_ns = std::max(r.feedback_end_max_ns, t.feedback_end_ns);
      const auto ph = static_cast<std::size_t>(t.phase);
      update_by_phase[ph].push_back(t.ns[idx(TimingSeries::kUpdate)]);
      cycle_by_phase[ph].push_back(t.ns[idx(TimingSeries::kCycle)]);
    }
    r.ticks += pr.ticks;
    r.deadline_misses += pr.deadline_misses;
    r.per_run.push_back(pr);
  }
  for (int k = 0; k < kNumTimingSeries; ++k) {
    const auto i = static_cast<std::size_t>(k);
    r.series[i] = timing_stats(values[i], misses[i]);
  }
  for (int p = 0; p < control::kNumPhases; ++p) {
    const auto i = static_cast<std::size_t>(p);
    if (update_by_phase[i].empty()) continue;
    TimingReport::PhaseRow row;
    row.phase = static_cast<control::Phase>(p);
    row.update = timing_stats(update_by_phase[i], 0);
    row.cycle = timing_stats(cycle_by_phase[i], 0);
    r.by_phase.push_back(row);
  }
  return r;
}

namespace {

JsonReport stats_json(const TimingStats& s) {
  return {{"count", s.count},
          {"p50_ns", s.p50_ns},
          {"p99_ns", s.p99_ns},
          {"p99_9_ns", s.p999_ns},
          {"max_ns", s.max_ns}};
}

std::string us(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 1e-3 * static_cast<double>(ns));
  return b;
}

}  // namespace

void print_timing_table(std::ostream& out, const TimingReport& r) {
  char line[256];
  out << "timing budget: " << r.experiment << ", SIL mode 1 (lockstep over the virtual buses); "
      << r.runs << (r.runs == 1 ? " run, " : " runs, ") << r.ticks << " control ticks; clock "
      << (r.clock ? "CLOCK_MONOTONIC" : "none (logical: compute times zero)") << "\n";
  out << "  realtime: " << r.realtime << "\n";
  out << "  period " << us(r.period_ns) << " us; the boards sample at its start, the host reads at "
      << us(r.read_at_ns) << " us; setpoints on " << r.setpoint_buses
      << " buses; the boards' frames were all on the wire by " << us(r.feedback_end_max_ns)
      << " us\n";
  std::snprintf(line, sizeof line, "  %-14s %9s %9s %9s %9s %7s\n", "us", "p50", "p99", "p99.9",
                "max", "misses");
  out << line;
  for (int k = 0; k < kNumTimingSeries; ++k) {
    const TimingStats& s = r.series[static_cast<std::size_t>(k)];
    std::snprintf(line, sizeof line, "  %-14s %9s %9s %9s %9s %7lld\n",
                  timing_series_name(static_cast<TimingSeries>(k)), us(s.p50_ns).c_str(),
                  us(s.p99_ns).c_str(), us(s.p999_ns).c_str(), us(s.max_ns).c_str(),
                  static_cast<long long>(s.misses));
    out << line;
  }
  out << "  latency = read_at + host_cycle + setpoint_wire (the setpoints' queueing and wire time "
         "after the read, busiest bus); misses: ticks in which the series alone exceeded the "
         "compute budget (period - read_at - setpoint_wire)\n";
  out << "  deadline misses: " << r.deadline_misses << " of " << r.ticks
      << " ticks (latency over the period, or a joint bus without its setpoint: "
      << r.missing_setpoints << ")";
  if (r.dropped_ticks > 0) out << "; " << r.dropped_ticks << " ticks not recorded (capacity)";
  out << "\n";
  out << "  by controller phase (us):  ticks   update p50 / p99.9 / max    host cycle p50 / p99.9 "
         "/ max\n";
  for (const TimingReport::PhaseRow& p : r.by_phase) {
    std::snprintf(line, sizeof line, "    %-18s %6lld   %7s %7s %7s      %7s %7s %7s\n",
                  control::phase_name(p.phase), static_cast<long long>(p.update.count),
                  us(p.update.p50_ns).c_str(), us(p.update.p999_ns).c_str(),
                  us(p.update.max_ns).c_str(), us(p.cycle.p50_ns).c_str(),
                  us(p.cycle.p999_ns).c_str(), us(p.cycle.max_ns).c_str());
    out << line;
  }
  out << "  target: a controller tick median <= 50 us, p99.9 <= 100 us (update "
         "above); wall-clock figures are reports, not pass/fail\n";
}

void write_timing_json(std::ostream& out, const TimingReport& r) {
  JsonReport series = JsonReport::array();
  for (int k = 0; k < kNumTimingSeries; ++k) {
    const TimingStats& s = r.series[static_cast<std::size_t>(k)];
    JsonReport row = {{"name", timing_series_name(static_cast<TimingSeries>(k))}};
    row.update(stats_json(s));
    row["misses"] = s.misses;
    series.push_back(std::move(row));
  }
  JsonReport by_phase = JsonReport::array();
  for (const TimingReport::PhaseRow& p : r.by_phase) {
    by_phase.push_back({{"phase", control::phase_name(p.phase)},
                        {"update", stats_json(p.update)},
                        {"host_cycle", stats_json(p.cycle)}});
  }
  JsonReport per_run = JsonReport::array();
  for (const TimingReport::Run& p : r.per_run) {
    per_run.push_back({{"ticks", p.ticks},
                       {"deadline_misses", p.deadline_misses},
                       {"recovered", p.recovered},
                       {"trigger_s", p.trigger_s},
                       {"touchdown_s", p.touchdown_s},
                       {"wall_s", p.wall_s}});
  }
  JsonReport report;
  report["experiment"] = r.experiment;
  report["clock"] = r.clock ? "CLOCK_MONOTONIC" : "none";
  report["realtime"] = r.realtime;
  report["runs"] = r.runs;
  report["period_ns"] = r.period_ns;
  report["read_at_ns"] = r.read_at_ns;
  report["setpoint_buses"] = r.setpoint_buses;
  report["ticks"] = r.ticks;
  report["dropped_ticks"] = r.dropped_ticks;
  report["deadline_misses"] = r.deadline_misses;
  report["missing_setpoints"] = r.missing_setpoints;
  report["feedback_end_max_ns"] = r.feedback_end_max_ns;
  report["series"] = std::move(series);
  report["by_phase"] = std::move(by_phase);
  report["per_run"] = std::move(per_run);
  write_json_report(out, report);
}

}  // namespace icub::hil
