// `icub-sil push-sweep`: the largest push recovered per stance, direction and step time, with
// stepping on and off, every push below it recovered: pushes in 0.5 N s steps up to the first
// that is not, then a bisection to the resolution (rectangular 0.1 s profiles on the chest,
// fixed seeds), beside the bounds J0 (balancing alone), J1 (one step) and J2 (two steps) of the
// cell's stance and step time (hil/experiments/push_bounds.hpp; docs/design.md, targets). Each
// stance's set-up runs once: on one foot (left, right) the experiment with that stance, two feet
// -> one foot -> the push's after_one_foot_s (1.35 s by default); on two feet the experiment with
// stance two_feet and the push at its at_s (a one-foot file's push: at 2 s). Every trial starts
// from a copy of its stance's snapshot (hil/experiments/push_runner.hpp). Prints a table and
// progress, writes the table as CSV and a plot (hil/plots/plot_push_sweep.py). A trial counts as
// recovered as in `push-recovery` (recovered(), hil/experiments/recovery.hpp: standing 3 s after
// the last touchdown, or after the push when no step was taken; no fall, no safe stop, no
// divergence). Exit status 0, 2 on bad options or I/O errors.
//
// Cells: per stance and direction, one with stepping off (at the experiment's step time) and one
// per step time with stepping on: a fixed T (StepConfig::adaptive_step_time off), or `adaptive`
// (on, nominal T 0.55 s; its bounds at min_step_time_s). Each is a scan of its own on its
// own copies of the snapshot (the snapshots themselves are only read), so the cells run
// concurrently on `jobs` threads (hil/experiments/work_pool.hpp). The table, the CSV and the plot
// are written in the cells' order (stance, direction, then stepping off and the step times as
// given) whatever the order they end in: the files are byte-identical for any jobs. Progress on
// err: one line per cell as it ends ("cell k/n done: ..." with the time elapsed). Each cell
// reports the steps taken (the controller's step_index at the end of the trial) at its largest
// impulse recovered.
//
// CSV columns: direction, dx, dy (world), step_time_s (adaptive: the nominal), stepping (0/1),
// largest_recovered_Ns, first_failed_Ns, j0_Ns, j1_Ns, trials, stance (left, right, two-feet),
// adaptive (0/1), j2_Ns, steps. J1 and J2 are NaN on the stepping-off rows.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace icub::hil {

// Push directions, named for the robot on its left foot (the right foot swings, at -y), world xy:
//   lateral           ( 0, -1)        toward the swing foot's side
//   inward            ( 0, +1)        toward the stance foot's side (no step of the swing foot
//                                     lands there without crossing)
//   forward, backward (+-1, 0)
//   diagonal          (+1, -1)/sqrt 2 forward and toward the swing foot's side
//   backward-lateral  (-1, -1)/sqrt 2 backward and toward the swing foot's side
//   forward-inward    (+1, +1)/sqrt 2 forward and toward the stance foot's side
//   backward-inward   (-1, +1)/sqrt 2 backward and toward the stance foot's side
// On the right foot the names keep their meaning relative to the swing foot: y is mirrored
// (lateral is +y, toward the left foot). On two feet they are the left foot's world directions
// (lateral -y, toward the right foot; the feet are symmetric, lateral and inward differ only by
// the sensors' noise and the plant's small asymmetries).
// `all` stands for the eight in this order: the four defaults, then the four above them.
// The default is the four of the earlier sweeps (lateral, forward, backward, diagonal): the
// table of docs/results.md, in half the run time of `all`.
std::vector<std::string> push_sweep_direction_names();  // the eight, in `all`'s order

std::vector<std::string> push_sweep_stance_names();  // left, right, two-feet (`all`'s order)

struct PushSweepOptions {
  std::string experiment_path;  // empty: the built-in paper experiment (its set-up and seed)
  // Names of push_sweep_stance_names() or `all`; each stance once.
  std::vector<std::string> stances = {"left"};
  // Names of push_sweep_direction_names() or `all`; each direction once.
  std::vector<std::string> directions = {"lateral", "forward", "backward", "diagonal"};
  // Each a number in [0.2, 2] s (as push-recovery's --step-time), distinct to the millisecond
  // (the CSV's), or `adaptive` (once).
  std::vector<std::string> step_times = {"0.3", "0.4", "0.5", "0.55", "0.6", "adaptive"};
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
