// `icub-sil timing [EXPERIMENT.yaml] [--repeat N] [--json FILE] [--realtime] [--no-clock]
// [--quiet]`: the timing budget of the host period in SIL mode 1
// (hil/experiments/timing_budget.hpp). Runs the push experiment (default: the built-in paper
// experiment) N times over the virtual CAN buses, timing every control tick with CLOCK_MONOTONIC:
// read, the controller's phases (estimation, stepping, dynamics, QP, torques, safety), the whole
// update, write, the host cycle, the setpoints' modelled queueing and wire time, and the
// sensor-to-setpoint latency; prints p50, p99, p99.9, max and misses per series, the deadline
// misses and the controller's update per phase, and writes the same as JSON. --realtime applies the
// real-time set-up of hil/runtime/realtime.hpp to the measuring thread (memory lock, stack
// prefault, SCHED_FIFO 80) and warns for each step the system refuses; --no-clock takes every
// compute time as zero (the lockstep's logical latency, deterministic). One progress line per run
// on stderr (--quiet: none).
//
// Wall-clock figures are reports: the exit status is 0 whatever they are (and whether the robot
// recovered), 2 on a bad option, a bad experiment file or an unwritable JSON path (the message
// names the option or the file).
#pragma once

#include <iosfwd>
#include <string>

namespace icub::hil {

struct TimingOptions {
  std::string experiment_path;  // empty: the built-in paper experiment
  int repeat = 1;               // runs (>= 1)
  std::string json_path;        // empty: none
  bool realtime = false;
  bool clock = true;  // false: --no-clock
  bool quiet = false;
};

[[nodiscard]] int timing_command(const TimingOptions& options, std::ostream& out,
                                 std::ostream& err);

}  // namespace icub::hil
