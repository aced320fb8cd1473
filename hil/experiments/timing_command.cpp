#include "hil/experiments/timing_command.hpp"

#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <ostream>
#include <sched.h>
#include <sstream>
#include <vector>

#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/timing_budget.hpp"
#include "hil/runtime/realtime.hpp"

namespace icub::hil {
namespace {

constexpr const char* kWho = "icub-sil timing: ";

std::string realtime_summary(const RealtimeReport& r) {
  std::ostringstream s;
  s << (r.scheduler_policy == SCHED_FIFO ? "SCHED_FIFO " + std::to_string(r.scheduler_priority)
                                         : std::string("not SCHED_FIFO"))
    << ", memory " << (r.memory_lock.status == StepStatus::kOk ? "locked" : "not locked")
    << ", stack " << (r.stack_prefault.status == StepStatus::kOk ? "prefaulted" : "not prefaulted");
  if (r.warnings() > 0) s << " (" << r.warnings() << " step(s) refused: see the warnings)";
  return s.str();
}

}  // namespace

int timing_command(const TimingOptions& o, std::ostream& out, std::ostream& err) {
  if (o.repeat < 1) {
    err << kWho << "error: --repeat: " << o.repeat << " runs; expected at least 1\n";
    return 2;
  }
  PushExperiment e;
  try {
    if (!o.experiment_path.empty()) e = load_push_experiment(o.experiment_path);
  } catch (const std::exception& ex) {
    err << kWho << "error: " << ex.what() << "\n";
    return 2;
  }
  const std::string name =
      o.experiment_path.empty() ? "the built-in paper experiment" : o.experiment_path;
  if (e.rate_hz != 1000) {
    err << kWho << "error: " << name << ": experiment.rate_hz " << e.rate_hz
        << ": the timing budget runs over CAN, whose topology is for a 1000 Hz controller\n";
    return 2;
  }
  // Opened before the runs: a bad path fails at once.
  std::unique_ptr<std::ofstream> json;
  if (!o.json_path.empty()) {
    json = std::make_unique<std::ofstream>(o.json_path);
    if (!*json) {
      err << kWho << "error: --json: cannot write " << o.json_path << "\n";
      return 2;
    }
  }

  std::string realtime = "not requested";
  if (o.realtime) {
    RealtimeConfig rc;  // memory lock, stack prefault, SCHED_FIFO 80; warnings only
    const RealtimeReport report = apply_realtime(rc);
    print_realtime_report(err, report);
    realtime = realtime_summary(report);
  }

  std::vector<TimingRun> runs;
  runs.reserve(static_cast<std::size_t>(o.repeat));
  TimingRunOptions ro;
  ro.clock = o.clock;
  for (int k = 0; k < o.repeat; ++k) {
    try {
      runs.push_back(run_timing(e, ro));
    } catch (const std::exception& ex) {
      err << kWho << "error: " << name << ": " << ex.what() << "\n";
      return 2;
    }
    if (!o.quiet) {
      const TimingRun& r = runs.back();
      char line[256];
      std::snprintf(
          line, sizeof line,
          "[timing] run %d/%d: %zu ticks, %.3f s simulated in %.2f s, %s%s%s, trigger "
          "%.3f s, touchdown %.3f s\n",
          k + 1, o.repeat, r.ticks.size(), r.result.simulated_s, r.wall_s,
          r.result.recovered ? "recovered" : "NOT recovered (",
          r.result.recovered ? "" : recovery_failure_names(r.result.recovery_failures).c_str(),
          r.result.recovered ? "" : ")", r.result.trigger_s, r.result.touchdown_s);
      err << line << std::flush;
    }
  }
  TimingReport report = summarise_timing(runs, name, o.clock);
  report.realtime = realtime;
  print_timing_table(out, report);
  if (json) {
    write_timing_json(*json, report);
    json->close();
    if (!*json) {
      err << kWho << "error: --json: writing " << o.json_path << " failed\n";
      return 2;
    }
    out << "  JSON: " << o.json_path << "\n";
  }
  return 0;
}

}  // namespace icub::hil
