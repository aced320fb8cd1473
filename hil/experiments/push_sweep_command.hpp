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
// Cells: per direction, one with stepping off (at the experiment's step time) and one per step
// time with stepping on; each is a bisection of its own on its own copies of the snapshot (the
// snapshot itself is only read), so the cells run concurrently on `jobs` threads
// (hil/experiments/work_pool.hpp). The table, the CSV and the plot are written in the cells'
// order whatever the order they end in: the files are byte-identical for any jobs. Progress on
// err: one line per cell as it ends ("cell k/n done: ..." with the time elapsed).
//
// CSV columns: direction, dx, dy, step_time_s, stepping (0/1), largest_recovered_Ns,
// first_failed_Ns, j0_Ns, j1_Ns, trials.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace icub::hil {

// Push directions, world xy, for the robot on its left foot (the right foot swings, at -y):
//   lateral           ( 0, -1)        toward the swing foot's side
//   inward            ( 0, +1)        toward the stance foot's side (no step of the swing foot
//                                     lands there without crossing)
//   forward, backward (+-1, 0)
//   diagonal          (+1, -1)/sqrt 2 forward and toward the swing foot's side
//   backward-lateral  (-1, -1)/sqrt 2 backward and toward the swing foot's side
//   forward-inward    (+1, +1)/sqrt 2 forward and toward the stance foot's side
//   backward-inward   (-1, +1)/sqrt 2 backward and toward the stance foot's side
// `all` stands for the eight in this order: the four defaults, then the four above them.
// The default is the four of the earlier sweeps (lateral, forward, backward, diagonal): the
// table of docs/results.md, in half the run time of `all`.
std::vector<std::string> push_sweep_direction_names();  // the eight, in `all`'s order

struct PushSweepOptions {
  std::string experiment_path;  // empty: the built-in paper experiment (its set-up and seed)
  // Names of push_sweep_direction_names() or `all`; each direction once.
  std::vector<std::string> directions = {"lateral", "forward", "backward", "diagonal"};
  // Each in [0.2, 2] s (as push-recovery's --step-time), distinct to the millisecond (the CSV's).
  std::vector<double> step_times_s = {0.3, 0.4, 0.5, 0.6};
  double resolution_Ns = 0.1;
  std::string csv_path;
  std::string plot_path;
  int jobs = 0;  // threads running cells: 0 one per core (default_jobs()), 1 serial; <= 1024
  bool progress = true;
  bool short_progress = false;  // progress lines without the cell's figures (CI logs)
};

[[nodiscard]] int push_sweep_command(const PushSweepOptions& options, std::ostream& out,
                                     std::ostream& err);

}  // namespace icub::hil
