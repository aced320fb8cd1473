// The timing budget of one host period in SIL mode 1 (hil/sil/can_loop.hpp): the paper's push
// experiment (or any experiment file, hil/experiments/push_experiment.hpp) runs over the virtual
// CAN buses with a CLOCK_MONOTONIC phase clock on the ControllerNode (read, update, write) and a
// tick observer on the Controller (control/tick_phases.hpp: estimation, stepping, dynamics, QP,
// torques, safety), and every control tick is recorded into arrays allocated before the run.
//
// The sensor-to-setpoint latency of a tick combines the modelled wire and the measured compute:
//   latency = (the last setpoint frame's end on the wire, from the boards' sample time t = k T)
//             + the host cycle's wall time (read + update + write)
// The boards sample and send at t; the host reads at t + read_at (700 us: the feedback is on the
// wire by then); in lockstep the setpoints are queued at that same virtual instant, so the bus
// model (BusObserver frame end times, worst-case stuffed wire time, arbitration) gives
//   setpoint_wire = last setpoint end - (t + read_at)   (queueing behind frames in flight + wire)
// on the busiest bus, and the compute the real host spends between its read and its write
// delays it by the cycle's wall time: latency = read_at + cycle + setpoint_wire. A tick misses
// its deadline when that exceeds the period (or a joint bus carried no setpoint in the period).
// Per series, "misses" counts the ticks in which that series alone exceeded the tick's compute
// budget, period - read_at - setpoint_wire (for setpoint_wire: period - read_at; for latency: the
// period), so the host cycle's misses are the deadline misses and the phases' say which phase
// took the budget. This assumes the wire state at the read does not change over the compute
// time (the boards send nothing between the read and the setpoints in this topology).
//
// Without a clock (TimingRunOptions::clock false) every compute time is zero and the latency is
// the logical one of the lockstep, deterministic: read_at + setpoint_wire. Frames are charged to
// the period in which their transmission starts. Wall-clock figures are reports, never pass/fail.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "control/command.hpp"
#include "control/tick_phases.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/sil/can_loop.hpp"

namespace icub::hil {

// What is timed per tick, ns. Phases of the controller's update as control/tick_phases.hpp
// (safety: saturation, the solver-failure hold, the safe stop's torques).
enum class TimingSeries : std::uint8_t {
  kRead,
  kEstimation,
  kStepping,
  kDynamics,
  kQp,
  kTorques,
  kSafety,
  kUpdate,        // the whole Controller::update (as the node timed it)
  kWrite,         // RobotInterface::write
  kCycle,         // the host cycle: read + update + write
  kSetpointWire,  // virtual: the setpoints' queueing + wire time after the read, busiest bus
  kLatency,       // boards' sample time -> last setpoint frame's end: read_at + cycle + wire
};
inline constexpr int kNumTimingSeries = 12;
const char* timing_series_name(TimingSeries s) noexcept;

// One control tick (a host period that ran read -> update -> write).
struct TickTiming {
  std::int64_t period = 0;  // k: the period [k T, (k + 1) T)
  std::array<std::int64_t, kNumTimingSeries> ns{};
  control::Phase phase = control::Phase::kStartup;  // the controller's phase after the tick
  std::uint8_t setpoint_buses = 0;                  // buses that carried a setpoint frame
  std::int64_t feedback_end_ns = 0;  // the boards' last frame of the period ends (from k T)
  bool deadline_miss = false;
};

// Records every control tick of a CanLoop: sets itself as the controller's tick observer, the
// node's phase clock and each bus's observer (replacing the candump recorder's, if any), for at
// most `capacity` periods from now (storage allocated here; recording is noexcept, heap-free).
// Detaches in its destructor. clock: CLOCK_MONOTONIC ns (hil/runtime/periodic_schedule.hpp's
// monotonic_now_ns) or nullptr (logical: compute times zero).
class TimingRecorder final : public control::TickObserver {
 public:
  using Clock = ControllerNode::Clock;
  TimingRecorder(CanLoop& loop, std::size_t capacity, Clock clock);
  ~TimingRecorder();
  TimingRecorder(const TimingRecorder&) = delete;
  TimingRecorder& operator=(const TimingRecorder&) = delete;

  void mark(control::TickPhase phase) noexcept override;
  // Completes the ticks (the last one's node phases, the wire times, latencies, misses); call
  // between periods, after the run. Idempotent.
  void finish() noexcept;

  const std::vector<TickTiming>& ticks() const noexcept { return ticks_; }
  std::int64_t dropped_ticks() const noexcept { return dropped_; }  // beyond the capacity
  int setpoint_buses_expected() const noexcept { return setpoint_buses_expected_; }

 private:
  struct BusTap final : firmware_if::BusObserver {
    TimingRecorder* recorder = nullptr;
    int host_node = 0;
    void on_frame(const firmware_if::CanFrame& frame, int sender, std::int64_t start_ns,
                  std::int64_t end_ns) noexcept override;
  };
  struct PeriodWire {
    std::int64_t setpoint_end_ns = 0;  // from the period's start
    std::int64_t feedback_end_ns = 0;
    std::uint8_t setpoint_buses = 0;
  };
  void take_node_phases() noexcept;

  CanLoop& loop_;
  Clock clock_;
  std::int64_t base_period_;
  std::int64_t period_ns_;
  std::int64_t read_at_ns_;
  int setpoint_buses_expected_ = 0;
  std::vector<TickTiming> ticks_;  // reserved: capacity
  std::vector<PeriodWire> wire_;   // per period from base_period_
  std::vector<BusTap> taps_;
  std::array<std::int64_t, control::kNumTickPhases> marks_{};
  int last_mark_ = -1;
  bool open_ = false;  // the last tick's node phases not taken yet
  std::int64_t dropped_ = 0;
};

struct TimingRunOptions {
  bool clock = true;                 // CLOCK_MONOTONIC; false: logical (compute times zero)
  std::ostream* progress = nullptr;  // the push runner's lines (one per simulated second)
};

// One run of an experiment over CAN (SIL mode 1) and its ticks.
struct TimingRun {
  PushResult result;  // as run_push_experiment's (without the CAN statistics)
  std::vector<TickTiming> ticks;
  std::int64_t dropped_ticks = 0;
  std::int64_t period_ns = 0, read_at_ns = 0;
  int setpoint_buses = 0;  // buses with joint boards (each should carry one setpoint a period)
  std::uint64_t control_cycles = 0;  // the node's (read -> update -> write) while recording
  double wall_s = 0.0;
};
// Throws what CanPushRunner throws (start-up failure, a rate other than 1000 Hz).
TimingRun run_timing(const PushExperiment& e, const TimingRunOptions& options = {});

struct TimingStats {
  std::int64_t count = 0;
  std::int64_t p50_ns = 0, p99_ns = 0, p999_ns = 0, max_ns = 0;  // nearest rank
  std::int64_t misses = 0;
};
// Nearest-rank percentiles of values (sorted in place) and the misses given.
TimingStats timing_stats(std::vector<std::int64_t>& values, std::int64_t misses) noexcept;

struct TimingReport {
  std::string experiment;  // the file, or "built-in"
  bool clock = true;
  std::string realtime = "not requested";  // the RT set-up, one line
  int runs = 0;
  std::int64_t period_ns = 0, read_at_ns = 0;
  int setpoint_buses = 0;
  std::int64_t ticks = 0;  // over all runs
  std::int64_t dropped_ticks = 0;
  std::int64_t deadline_misses = 0;
  std::int64_t missing_setpoints = 0;    // ticks with a joint bus silent in the period
  std::int64_t feedback_end_max_ns = 0;  // the boards' frames all on the wire by (virtual)
  std::array<TimingStats, kNumTimingSeries> series{};
  // The controller's update and the host cycle per controller phase (ticks ending in it).
  struct PhaseRow {
    control::Phase phase = control::Phase::kStartup;
    TimingStats update, cycle;
  };
  std::vector<PhaseRow> by_phase;
  struct Run {
    std::int64_t ticks = 0, deadline_misses = 0;
    bool recovered = false;
    double trigger_s = -1.0, touchdown_s = -1.0, wall_s = 0.0;
  };
  std::vector<Run> per_run;
};

TimingReport summarise_timing(const std::vector<TimingRun>& runs, const std::string& experiment,
                              bool clock);

// The table (us) and the JSON (ns integers; hil/runtime/json_report.hpp).
void print_timing_table(std::ostream& out, const TimingReport& report);
void write_timing_json(std::ostream& out, const TimingReport& report);

}  // namespace icub::hil
