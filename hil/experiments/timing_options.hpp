// The `timing` command's options on a CLI11 app (icub-sil timing, tests/bench's timing_bench):
// one definition for both. Header only, so that icub_hil_timing does not depend on CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include "hil/experiments/timing_command.hpp"
#include "hil/runtime/cli_checks.hpp"

namespace icub::hil {

inline void add_timing_options(CLI::App& app, TimingOptions& o) {
  app.add_option(
      "experiment", o.experiment_path,
      "Experiment file (hil/experiments/push_experiment.hpp; default: the built-in paper "
      "experiment); its rate must be 1000 Hz (over CAN)");
  app.add_option("--repeat", o.repeat, "Runs of the experiment (default 1)")
      ->check(cli::integer_in(1, 100000));
  app.add_option("--json", o.json_path, "Write the report as JSON to this file");
  app.add_flag("--realtime", o.realtime,
               "Real-time set-up of the measuring thread (mlockall, stack prefault, SCHED_FIFO "
               "80; hil/runtime/realtime.hpp); each refused step is a warning");
  // A callback taking no count: CLI11's counting flag function lets std::stoll's exception out
  // on "--no-clock=abc" (std::terminate), and would take "--no-clock=0" as the flag given.
  app.add_flag_callback(
      "--no-clock", [&o] { o.clock = false; },
      "No clock: compute times zero, the lockstep's logical latency only "
      "(deterministic)");
  app.add_flag("--quiet", o.quiet, "No progress lines on stderr");
}

}  // namespace icub::hil
