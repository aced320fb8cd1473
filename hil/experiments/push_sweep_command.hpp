// `icub-sil push-sweep`: the largest push recovered from one-foot balance, per direction and step
// time, with stepping on and off, by bisection on the impulse (rectangular 0.1 s profiles on the
// chest, fixed seeds), against the bounds J0 (balancing alone) and J1 (one step;
// docs/design.md, targets). The set-up (two feet -> one foot -> 1.35 s) runs once; every trial
// starts from a copy of that snapshot (hil/experiments/push_runner.hpp). Prints a table and
// progress, writes the table as CSV and a plot (hil/plots/plot_push_sweep.py). A trial counts as
// recovered as in `push-recovery` (recovered(), hil/experiments/recovery.hpp: standing 3 s after
// the touchdown, or after the push when no step was taken; no fall, no safe stop, no divergence).
// Exit status 0, 2 on bad options or I/O errors.
//
// CSV columns: direction, dx, dy, step_time_s, stepping (0/1), largest_recovered_Ns,
// first_failed_Ns, j0_Ns, j1_Ns, trials.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace icub::hil {

struct PushSweepOptions {
  std::string experiment_path;  // empty: the built-in paper experiment (its set-up and seed)
  std::vector<std::string> directions = {"lateral", "forward", "backward", "diagonal"};
  std::vector<double> step_times_s = {0.3, 0.4, 0.5, 0.6};
  double resolution_Ns = 0.1;
  std::string csv_path;
  std::string plot_path;
  bool progress = true;
};

// Direction names: lateral (0, -1: toward the swing foot), forward (1, 0), backward (-1, 0),
// diagonal (1, -1)/sqrt 2 (forward and toward the swing foot).
[[nodiscard]] int push_sweep_command(const PushSweepOptions& options, std::ostream& out,
                                     std::ostream& err);

}  // namespace icub::hil
