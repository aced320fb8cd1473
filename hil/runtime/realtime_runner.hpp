// The real-time runner: a ControllerNode (hil/runtime/controller_node.hpp) on real transports
// (SocketCAN on the robot or vcan, the cross-process virtual bus in paced SIL), in ros2_control's
// lifecycle:
//
//   configure  RealtimeRunner(config, interface names); wrap(transport) for each bus; build the
//              node on the wrapped transports                            (allocates, may throw)
//   activate   run(): the logger thread starts, then mlockall, stack prefault, SCHED_FIFO and
//              affinity for this thread (hil/runtime/realtime.hpp; warnings, or an error when
//              required)
//   each period, on an absolute CLOCK_MONOTONIC grid (hil/runtime/periodic_schedule.hpp):
//              node.cycle(now): start-up step, or read -> update -> write, or a stop step; a
//              state record and every frame sent or received into the telemetry rings
//   deactivate the safe stop: SIGINT/SIGTERM, the duration's end, a strict overrun fault and the
//              controller's own faults all go through ControllerNode's safe stop (the boards
//              switched to position hold at once, then idle once supported); run() returns when the
//              node has stopped, failed, or held position for exit_holding_after_s without support
//              (the boards keep holding: position mode has no setpoint watchdog)
//
// Nothing in the period allocates, locks, throws or does I/O: telemetry goes through
// preallocated lock-free rings to the logger thread, which writes the CSV state log, the candump
// log and the progress lines (one per second).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "firmware_if/transport.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/runtime/csv_columns.hpp"
#include "hil/runtime/periodic_schedule.hpp"
#include "hil/runtime/realtime.hpp"
#include "hil/runtime/telemetry_logger.hpp"

namespace icub::hil {

// Called in the period around node.cycle() (a supervisor's requests in, the controller's status
// out: hil/runtime/supervisor_link.hpp). Real-time rules apply: noexcept, no heap,
// no locks, no I/O.
class RunnerHook {
 public:
  virtual ~RunnerHook() = default;
  virtual void before_cycle(ControllerNode& node, double now_s) noexcept = 0;
  virtual void after_cycle(const ControllerNode& node, double now_s) noexcept = 0;
};

struct RunnerConfig {
  std::int64_t period_ns = 1'000'000;  // the controller's period (its logical time step)
  std::int64_t start_ns = 0;           // the first release, CLOCK_MONOTONIC (0: 10 ms after run())
  // Wall-clock time per controller time, >= 1: the schedule's period is period_ns * time_scale
  // while the controller's clock still advances by period_ns per cycle (an emulated host slower
  // than real time). Only over buses without real boards (vcan, shared memory): the run command
  // refuses it otherwise.
  double time_scale = 1.0;
  RealtimeConfig realtime;
  OverrunConfig overrun;              // kStrict on the robot, kLenient in SIL
  double duration_s = 0.0;            // > 0: stop (safe stop) after this long
  bool supported = false;             // the robot is held: the shut-down may idle the boards
  double exit_holding_after_s = 5.0;  // in position hold without support, then return
  bool handle_signals = true;         // SIGINT/SIGTERM -> safe stop (hil/runtime/stop_signal.hpp)
  std::string csv_path;               // the state log ("" none)
  int csv_every = 1;                  // a state record every this many periods
  std::string candump_path;           // the frames the host sent and received ("" none)
  std::ostream* progress = nullptr;   // one line per second, written by the logger thread
  RunnerHook* hook = nullptr;         // around each period's node.cycle() (must outlive run())
};

// The robot configuration file's runner: section (hil/runtime/robot_config.hpp). Not in the file:
// the period (the controller's period_s), the start time, the progress stream, the hook and
// handle_signals (a deployed controller always takes SIGINT/SIGTERM as a safe stop).
template <class V>
void visit(V& v, RunnerConfig& c) {
  using namespace config;
  v.section("realtime", c.realtime);
  v.section("overrun", c.overrun);
  v.number("duration_s", c.duration_s, "s, > 0: safe stop after this long (0: until stopped)",
           closed(0.0, 1.0e7));
  v.number("time_scale", c.time_scale,
           "wall-clock time per controller time (above 1 only with every bus vcan or shared "
           "memory: a time-dilated SIL run)",
           closed(1.0, 1000.0));
  v.flag("supported", c.supported, "the robot is held: the shut-down may idle the boards");
  v.number("exit_holding_after_s", c.exit_holding_after_s,
           "s, in position hold without support this long, then return", closed(0.0, 3600.0));
  v.text("csv_path", c.csv_path, "the state log (CSV; \"\": none)");
  v.integer("csv_every", c.csv_every, "a state record every this many periods", at_least(1));
  v.text("candump_path", c.candump_path,
         "the frames the host sent and received (candump -l; \"\": none)");
}

// One state record (the CSV's row): what the period did and the controller's estimate.
struct RunnerRecord {
  double time_s = 0.0;
  std::uint8_t node_state = 0;
  std::uint8_t phase = 0;
  std::uint32_t faults = 0;
  std::int64_t cycle_ns = 0;  // node.cycle()'s duration
  std::int64_t read_ns = 0, update_ns = 0, write_ns = 0;
  std::int64_t lateness_ns = 0;  // the wake-up after the release
  std::array<double, 3> com_W{};
  std::array<double, 2> icp_W{};
  std::array<double, model::kNumJoints> tau_Nm{};
};
// The state log's columns (hil/runtime/csv_columns.hpp): header and rows from this one list.
void csv_node_state(std::ostream& o, std::uint8_t node_state);
void csv_phase(std::ostream& o, std::uint8_t phase);
template <class V>
void visit_columns(V& v, const RunnerRecord& r) {
  v.column("time_s", r.time_s, CsvFixed{6});
  v.column("node_state", r.node_state, csv_node_state);
  v.column("phase", r.phase, csv_phase);
  v.column("faults", r.faults);
  v.column("cycle_us", r.cycle_ns, csv_ns_as_us);
  v.column("read_us", r.read_ns, csv_ns_as_us);
  v.column("update_us", r.update_ns, csv_ns_as_us);
  v.column("write_us", r.write_ns, csv_ns_as_us);
  v.column("lateness_us", r.lateness_ns, csv_ns_as_us);
  v.axes("com_est_", "xyz", "_m", r.com_W);
  v.axes("icp_est_", "xy", "_m", r.icp_W);
  v.joints("tau_", "_Nm", r.tau_Nm);
}
std::string runner_csv_header();

struct RunnerReport {
  RealtimeReport realtime;
  ScheduleCounters schedule;
  ScheduleFault schedule_fault = ScheduleFault::kNone;
  std::int64_t worst_wakeup_latency_ns = 0;
  TelemetryStats telemetry;
  NodeState final_state = NodeState::kStartingUp;
  StopCause stop_cause = StopCause::kNone;
  int stop_signal = 0;  // the signal that asked for the stop (0: none)
  double ran_s = 0.0;
  std::int64_t periods = 0;
  std::string error;  // start-up/shut-down failure text
};
void print_runner_report(std::ostream& out, const RunnerReport& r);

class RealtimeRunner {
 public:
  // interfaces: the bus names for the candump log, in bus order. Opens the log files (throws
  // std::runtime_error naming a file that cannot be written).
  RealtimeRunner(const RunnerConfig& config, const std::vector<std::string>& interfaces);
  ~RealtimeRunner();
  RealtimeRunner(const RealtimeRunner&) = delete;
  RealtimeRunner& operator=(const RealtimeRunner&) = delete;

  // The transport of bus `interface` with its frames logged; owned by the runner (build the
  // node on it).
  firmware_if::CanTransport* wrap(firmware_if::CanTransport& inner, int interface);

  // activate, the periods, deactivate (see above). Blocks until the node is done.
  [[nodiscard]] RunnerReport run(ControllerNode& node);

  // Safe stop from another thread (tests; the signal handler's flag does the same).
  void request_stop() noexcept;

 private:
  class LoggedTransport;
  void log_period(const ControllerNode& node, double now_s, std::int64_t cycle_ns,
                  std::int64_t lateness_ns) noexcept;

  RunnerConfig config_;
  std::unique_ptr<TelemetryLogger<RunnerRecord>> logger_;
  std::vector<std::unique_ptr<LoggedTransport>> transports_;
  std::int64_t period_index_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace icub::hil
