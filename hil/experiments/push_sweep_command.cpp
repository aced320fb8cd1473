#include "hil/experiments/push_sweep_command.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "hil/experiments/crossing_reach.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/experiments/run_files.hpp"
#include "hil/experiments/work_pool.hpp"
#include "hil/runtime/csv_columns.hpp"

namespace icub::hil {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxJobs = 1024;
constexpr double kScanGrid_Ns = 0.5;  // the sweep's scan: every push on this grid up to its figure
constexpr double kTwoFeetPushAt_s = 2.0;     // the two-feet set-up's push, for a one-foot file
constexpr double kAdaptiveNominal_s = 0.55;  // the adaptive cells' nominal step time

enum class SweepStance { kLeft, kRight, kTwoFeet };
struct NamedStance {
  const char* name;
  SweepStance stance;
};
constexpr NamedStance kStances[] = {{"left", SweepStance::kLeft},
                                    {"right", SweepStance::kRight},
                                    {"two-feet", SweepStance::kTwoFeet}};

// The directions of push_sweep_command.hpp, as signs of world x and y (a diagonal is scaled to
// unit length).
struct NamedDirection {
  const char* name;
  double x, y;
};
constexpr NamedDirection kDirections[] = {
    {"lateral", 0.0, -1.0},       {"forward", 1.0, 0.0},          {"backward", -1.0, 0.0},
    {"diagonal", 1.0, -1.0},      {"inward", 0.0, 1.0},           {"backward-lateral", -1.0, -1.0},
    {"forward-inward", 1.0, 1.0}, {"backward-inward", -1.0, 1.0},
};

std::array<double, 2> direction_of(const std::string& name) {
  for (const NamedDirection& d : kDirections) {
    if (name != d.name) continue;
    const double k = d.x != 0.0 && d.y != 0.0 ? std::sqrt(0.5) : 1.0;
    return {d.x * k, d.y * k};
  }
  std::string known;
  for (const NamedDirection& d : kDirections) known += std::string(d.name) + ", ";
  throw std::invalid_argument("--directions: unknown direction '" + name + "', expected " + known +
                              "or all");
}

// The directions asked for, `all` expanded; each once.
std::vector<std::string> expand_directions(const std::vector<std::string>& given) {
  std::vector<std::string> names;
  for (const std::string& n : given) {
    if (n == "all") {
      for (const NamedDirection& d : kDirections) names.emplace_back(d.name);
    } else {
      (void)direction_of(n);
      names.push_back(n);
    }
  }
  if (names.empty()) throw std::invalid_argument("--directions: expected at least one direction");
  std::set<std::string> seen;
  for (const std::string& n : names) {
    if (!seen.insert(n).second) {
      throw std::invalid_argument("--directions: '" + n +
                                  "' is given twice (`all` includes every direction)");
    }
  }
  return names;
}

// The stances asked for, `all` expanded; each once.
std::vector<SweepStance> expand_stances(const std::vector<std::string>& given) {
  std::vector<SweepStance> stances;
  for (const std::string& n : given) {
    bool known = false;
    for (const NamedStance& s : kStances) {
      if (n == "all" || n == s.name) {
        stances.push_back(s.stance);
        known = true;
      }
    }
    if (!known) {
      throw std::invalid_argument("--stance: unknown stance '" + n +
                                  "', expected left, right, two-feet or all");
    }
  }
  if (stances.empty()) throw std::invalid_argument("--stance: expected at least one stance");
  std::set<SweepStance> seen;
  for (const SweepStance s : stances) {
    if (!seen.insert(s).second) {
      throw std::invalid_argument(std::string("--stance: '") + kStances[static_cast<int>(s)].name +
                                  "' is given twice (`all` includes every stance)");
    }
  }
  return stances;
}

// A cell's step time: a fixed T, or the adaptive step time (nominal kAdaptiveNominal_s).
struct StepTimeCell {
  double T_s = 0.0;
  bool adaptive = false;
};

// Numbers in [0.2, 2] s, distinct at the CSV's millisecond, and `adaptive` at most once.
std::vector<StepTimeCell> parse_step_times(const std::vector<std::string>& given) {
  if (given.empty()) throw std::invalid_argument("--step-times: expected at least one");
  std::vector<StepTimeCell> cells;
  std::set<long> seen;
  bool adaptive = false;
  for (const std::string& text : given) {
    if (text == "adaptive") {
      if (adaptive) throw std::invalid_argument("--step-times: 'adaptive' is given twice");
      adaptive = true;
      cells.push_back({kAdaptiveNominal_s, true});
      continue;
    }
    char* end = nullptr;
    const double T = std::strtod(text.c_str(), &end);
    if (text.empty() || end == nullptr || *end != '\0' || !(T >= 0.2 && T <= 2.0)) {
      throw std::invalid_argument("--step-times: expected values in [0.2, 2] s or adaptive, got '" +
                                  text + "'");
    }
    if (!seen.insert(std::lround(T * 1000.0)).second) {
      char buf[96];
      std::snprintf(buf, sizeof buf,
                    "--step-times: %.3f s is given twice (expected distinct values, to the "
                    "millisecond)",
                    T);
      throw std::invalid_argument(buf);
    }
    cells.push_back({T, false});
  }
  return cells;
}

unsigned resolve_jobs(int jobs) {
  if (jobs < 0 || jobs > kMaxJobs) {
    throw std::invalid_argument("--jobs: expected an integer in [1, 1024] (0: one per core)");
  }
  return jobs == 0 ? default_jobs() : static_cast<unsigned>(jobs);
}

struct Limit {
  double recovered_Ns = 0.0;  // largest impulse recovered
  double failed_Ns = 0.0;     // smallest impulse tried that was not
  int trials = 0;
  int steps = 0;  // the steps taken at recovered_Ns (0 without a push)
};

// The largest push recovered with every push below it recovered: pushes of grid, 2 grid, ... up
// to the first that is not (recovery is not monotone in the impulse: a bisection alone reported
// 17.0 N s where 15 N s fell), then a bisection between the last recovered and that one to
// `resolution`. hi: the largest impulse tried. Every trial runs on a copy of snapshot, which is
// only read.
Limit largest_recovered(const PushRunner& snapshot, bool stepping, double step_time_s,
                        std::array<double, 2> d, double hi, double resolution) {
  int steps = 0;
  auto recovered = [&](double impulse) {
    auto run = std::make_unique<PushRunner>(snapshot);
    run->set_stepping(stepping, control::PlacementModel::kFlip, step_time_s);
    const PushResult r = run->run_push(impulse, d, nullptr, nullptr);
    steps = r.num_steps;
    return r.recovered;
  };
  Limit l;
  double lo = 0.0;
  const double grid = std::max(kScanGrid_Ns, resolution);
  for (int k = 1;; ++k) {
    const double J = std::min(k * grid, hi);
    ++l.trials;
    if (!recovered(J)) {
      hi = J;
      break;
    }
    lo = J;
    l.steps = steps;
    if (J >= hi) {
      l.recovered_Ns = hi;
      l.failed_Ns = kNaN;
      return l;
    }
  }
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    ++l.trials;
    if (recovered(mid)) {
      lo = mid;
      l.steps = steps;
    } else {
      hi = mid;
    }
  }
  l.recovered_Ns = lo;
  l.failed_Ns = hi;
  return l;
}

// A stance's set-up: its snapshot, its name, its directions' y sign (the right foot mirrors y).
struct StanceSetup {
  SweepStance stance = SweepStance::kLeft;
  const PushRunner* snapshot = nullptr;
  double y_sign = 1.0;
};

// What every cell reads; nothing in it is written once the cells start.
struct SweepPlan {
  std::vector<StanceSetup> stances;
  std::vector<std::string> names;           // the directions
  std::vector<std::array<double, 2>> dirs;  // per stance and direction, world
  std::vector<double> j0_Ns, hi_Ns;         // per stance and direction, from the snapshot
  std::vector<StepTimeCell> step_times;
  double off_step_time_s = 0.0;  // the experiment's: the stepping-off cells' rows
  double resolution_Ns = 0.0;
  double two_feet_push_at_s = 0.0;  // the two-feet set-up's push time
  // Per one-foot stance: how far a crossing step could reach (crossing_reach.hpp).
  std::vector<std::string> crossing_lines;

  // Per stance, per direction: stepping off, then stepping on at each step time.
  std::size_t per_direction() const noexcept { return 1 + step_times.size(); }
  std::size_t per_stance() const noexcept { return names.size() * per_direction(); }
  std::size_t cells() const noexcept { return stances.size() * per_stance(); }
  std::size_t stance(std::size_t cell) const noexcept { return cell / per_stance(); }
  std::size_t direction(std::size_t cell) const noexcept {
    return cell % per_stance() / per_direction();
  }
  // The index of the cell's (stance, direction) in dirs, j0_Ns and hi_Ns.
  std::size_t pair(std::size_t cell) const noexcept { return cell / per_direction(); }
  // The first cell of the cell's (stance, direction): its stepping-off cell.
  std::size_t off_cell(std::size_t cell) const noexcept { return pair(cell) * per_direction(); }
  // -1: stepping off; else the index of the step time.
  long step_time(std::size_t cell) const noexcept {
    return static_cast<long>(cell % per_direction()) - 1;
  }
};

const char* stance_name(SweepStance s) noexcept { return kStances[static_cast<int>(s)].name; }

SweepPlan make_plan(std::vector<StanceSetup> stances, const PushSweepOptions& o,
                    std::vector<std::string> names, std::vector<StepTimeCell> step_times,
                    double off_step_time_s) {
  SweepPlan p;
  p.stances = std::move(stances);
  p.names = std::move(names);
  p.step_times = std::move(step_times);
  p.off_step_time_s = off_step_time_s;
  p.resolution_Ns = o.resolution_Ns;
  for (const StanceSetup& s : p.stances) {
    for (const std::string& n : p.names) {
      std::array<double, 2> d = direction_of(n);
      if (d[1] != 0.0) d[1] *= s.y_sign;  // no -0 in the CSV
      const PushBounds b = s.snapshot->bounds(d);
      p.dirs.push_back(d);
      p.j0_Ns.push_back(b.j0_Ns);
      // The scan's upper end: J1 for an instantaneous step of the largest length, above
      // anything the steps take (a reach of 0, never on a support holding the CoM: 1 N s).
      const double l = s.snapshot->loop().controller().config().step.limits.max_step_length_m;
      p.hi_Ns.push_back(b.r_max_m > 0.0 ? b.j0_Ns / b.r_max_m * (b.r_max_m + l) : 1.0);
    }
    if (s.stance != SweepStance::kTwoFeet) {
      const model::Foot foot =
          s.stance == SweepStance::kLeft ? model::Foot::kLeft : model::Foot::kRight;
      p.crossing_lines.push_back(crossing_reach_summary(
          model::icub_model(), s.snapshot->loop().controller().config(), foot));
    }
  }
  return p;
}

struct CellResult {
  Limit limit;
  double j0_Ns = 0.0, j1_Ns = kNaN, j2_Ns = kNaN;  // the bounds (J1, J2 NaN without stepping)
  double seconds = 0.0;                            // wall time
};

// One cell, on copies of the snapshot of its own.
CellResult run_cell(const SweepPlan& p, std::size_t cell) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t k = p.pair(cell);
  const PushRunner& snapshot = *p.stances[p.stance(cell)].snapshot;
  const long t = p.step_time(cell);
  CellResult r;
  if (t < 0) {
    r.limit = largest_recovered(snapshot, false, p.off_step_time_s, p.dirs[k], p.hi_Ns[k],
                                p.resolution_Ns);
    r.j0_Ns = p.j0_Ns[k];
  } else {
    const StepTimeCell& T = p.step_times[static_cast<std::size_t>(t)];
    auto at_T = std::make_unique<PushRunner>(snapshot);
    at_T->set_stepping(true, control::PlacementModel::kFlip, T.T_s);
    if (at_T->loop().controller().config().step.adaptive_step_time != T.adaptive) {
      at_T->set_adaptive_step_time(T.adaptive);
    }
    const PushBounds b = at_T->bounds(p.dirs[k]);
    r.j0_Ns = b.j0_Ns;
    r.j1_Ns = b.j1_Ns;
    r.j2_Ns = b.j2_Ns;
    r.limit = largest_recovered(*at_T, true, T.T_s, p.dirs[k], p.hi_Ns[k], p.resolution_Ns);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

// One row of the sweep's CSV: a stance, direction and step time, stepping off (balancing alone)
// or on.
struct SweepCsvRecord {
  std::string direction;
  double dx = 0.0, dy = 0.0;  // the push's direction, world
  double step_time_s = 0.0;
  int stepping = 0;
  Limit limit;
  double j0_Ns = 0.0, j1_Ns = 0.0, j2_Ns = 0.0;  // the bounds (J1, J2 NaN without stepping)
  std::string stance;
  int adaptive = 0;
};

template <class V>
void visit_columns(V& v, const SweepCsvRecord& r) {
  v.column("direction", r.direction);
  v.column("dx", r.dx, CsvFixed{6});
  v.column("dy", r.dy, CsvFixed{6});
  v.column("step_time_s", r.step_time_s, CsvFixed{3});
  v.column("stepping", r.stepping);
  v.column("largest_recovered_Ns", r.limit.recovered_Ns, CsvFixed{4});
  v.column("first_failed_Ns", r.limit.failed_Ns, CsvFixed{4});
  v.column("j0_Ns", r.j0_Ns, CsvFixed{4});
  v.column("j1_Ns", r.j1_Ns, CsvFixed{4});
  v.column("trials", r.limit.trials);
  v.column("stance", r.stance);
  v.column("adaptive", r.adaptive);
  v.column("j2_Ns", r.j2_Ns, CsvFixed{4});
  v.column("steps", r.limit.steps);
}

void write_row(std::ostream& csv, const SweepCsvRecord& r) {
  CsvStreamWriter w(csv);
  visit_columns(w, r);
  csv << '\n';
}

// The step time's column: "0.30", or "adapt" for the adaptive step time.
std::string step_time_text(const StepTimeCell& T) {
  if (T.adaptive) return "adapt";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", T.T_s);
  return buf;
}

// The table and the CSV, a cell at a time in the cells' order.
class SweepWriter {
 public:
  SweepWriter(const SweepPlan& p, const std::vector<CellResult>& results, std::ostream& out,
              std::ofstream& csv)
      : p_(p), results_(results), out_(out), csv_(csv) {
    for (const std::string& n : p.names) width_ = std::max(width_, static_cast<int>(n.size()));
  }

  void header(double resolution_Ns) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-8s  %-*s", "stance", width_, "direction");
    out_ << "push sweep (FLIP, every push recovered in " << kScanGrid_Ns
         << " N s steps up to the figure, bisection to " << resolution_Ns
         << " N s; J0, J1, J2: docs/design.md, targets; adapt: the adaptive step time, nominal "
         << kAdaptiveNominal_s << " s, bounds at its shortest)\n";
    for (const StanceSetup& s : p_.stances) {
      if (s.stance == SweepStance::kTwoFeet) {
        out_ << "two-feet: the push at " << p_.two_feet_push_at_s
             << " s on two feet; directions as on the left foot\n";
      }
    }
    for (const std::string& line : p_.crossing_lines) out_ << line << '\n';
    out_ << buf
         << "  T (s)  balancing alone (N s)  stepping (N s)  steps    J0     J1     J2   "
            "step/alone  step/J1\n";
  }

  void cell(std::size_t c) {
    const std::size_t k = p_.pair(c);
    const long t = p_.step_time(c);
    const CellResult& r = results_[c];
    const std::string& name = p_.names[p_.direction(c)];
    const char* stance = stance_name(p_.stances[p_.stance(c)].stance);
    const std::array<double, 2> d = p_.dirs[k];
    if (t < 0) {
      if (csv_) {
        write_row(csv_, {name, d[0], d[1], p_.off_step_time_s, 0, r.limit, r.j0_Ns, kNaN, kNaN,
                         stance, 0});
      }
      return;
    }
    const StepTimeCell& T = p_.step_times[static_cast<std::size_t>(t)];
    const Limit& off = results_[p_.off_cell(c)].limit;
    const Limit& on = r.limit;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%-8s  %-*s  %5s  %21.2f  %14.2f  %5d  %5.2f  %5.2f  %5.2f  %10.2f  %7.2f\n",
                  stance, width_, name.c_str(), step_time_text(T).c_str(), off.recovered_Ns,
                  on.recovered_Ns, on.steps, r.j0_Ns, r.j1_Ns, r.j2_Ns,
                  off.recovered_Ns > 0.0 ? on.recovered_Ns / off.recovered_Ns : kNaN,
                  on.recovered_Ns / r.j1_Ns);
    out_ << buf << std::flush;
    if (csv_) {
      write_row(csv_, {name, d[0], d[1], T.T_s, 1, on, r.j0_Ns, r.j1_Ns, r.j2_Ns, stance,
                       T.adaptive ? 1 : 0});
    }
  }

 private:
  const SweepPlan& p_;
  const std::vector<CellResult>& results_;
  std::ostream& out_;
  std::ofstream& csv_;
  int width_ = 9;  // "direction"'s width at least
};

// "cell k/n done: ..." as a cell ends, with the time since the command started.
void progress_line(std::ostream& err, const SweepPlan& p, const CellResult& r, std::size_t c,
                   std::size_t done, double elapsed_s, bool short_line) {
  char buf[320];
  const long t = p.step_time(c);
  if (short_line) {
    std::snprintf(buf, sizeof buf, "[push-sweep] cell %zu/%zu done: %.1f s elapsed\n", done,
                  p.cells(), elapsed_s);
  } else {
    char what[64] = "stepping off";
    if (t >= 0) {
      const StepTimeCell& T = p.step_times[static_cast<std::size_t>(t)];
      if (T.adaptive) {
        std::snprintf(what, sizeof what, "stepping on, T adaptive");
      } else {
        std::snprintf(what, sizeof what, "stepping on, T %.2f s", T.T_s);
      }
    }
    std::snprintf(buf, sizeof buf,
                  "[push-sweep] cell %zu/%zu done: %s, %s, %s: %.2f N s recovered, %d steps, %d "
                  "trials in %.1f s (%.1f s elapsed)\n",
                  done, p.cells(), stance_name(p.stances[p.stance(c)].stance),
                  p.names[p.direction(c)].c_str(), what, r.limit.recovered_Ns, r.limit.steps,
                  r.limit.trials, r.seconds, elapsed_s);
  }
  err << buf << std::flush;
}

// The cells on `jobs` threads; the table and CSV rows in the cells' order.
void run_sweep(const SweepPlan& p, unsigned jobs, const PushSweepOptions& o, std::ostream& out,
               std::ofstream& csv, std::ostream& err, std::chrono::steady_clock::time_point start) {
  std::vector<CellResult> results(p.cells());
  SweepWriter writer(p, results, out, csv);
  writer.header(p.resolution_Ns);
  auto elapsed = [start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const std::size_t threads = std::min<std::size_t>(jobs, p.cells());
  if (o.progress) {
    err << "[push-sweep] set-up done: " << p.cells() << " cells on " << threads
        << (threads == 1 ? " thread\n" : " threads\n") << std::flush;
  }
  std::size_t done = 0;
  run_ordered(
      p.cells(), jobs, [&](std::size_t c) { results[c] = run_cell(p, c); },
      [&](std::size_t c) {
        ++done;
        if (o.progress) progress_line(err, p, results[c], c, done, elapsed(), o.short_progress);
      },
      [&](std::size_t c) { writer.cell(c); });
}

// The experiment a stance's set-up runs (push_sweep_command.hpp): the stance replaced, the push
// timed for it.
PushExperiment stance_experiment(const PushExperiment& base, SweepStance stance) {
  PushExperiment e = base;
  ExperimentPush& push = e.pushes.at(0);
  if (stance == SweepStance::kTwoFeet) {
    e.two_feet = true;
    if (!base.two_feet) {
      push.timing = PushTiming::kAt;
      push.delay_s = kTwoFeetPushAt_s;
    }
  } else {
    e.two_feet = false;
    e.stance = stance == SweepStance::kLeft ? model::Foot::kLeft : model::Foot::kRight;
    if (base.two_feet) {
      push.timing = PushTiming::kAfterOneFoot;
      push.delay_s = ExperimentPush{}.delay_s;
    }
  }
  return e;
}

}  // namespace

std::vector<std::string> push_sweep_stance_names() {
  std::vector<std::string> names;
  for (const NamedStance& s : kStances) names.emplace_back(s.name);
  return names;
}

std::vector<std::string> push_sweep_direction_names() {
  std::vector<std::string> names;
  for (const NamedDirection& d : kDirections) names.emplace_back(d.name);
  return names;
}

int push_sweep_command(const PushSweepOptions& o, std::ostream& out, std::ostream& err) {
  constexpr const char* kName = "icub-sil push-sweep";
  const auto start = std::chrono::steady_clock::now();
  try {
    if (!(o.resolution_Ns > 0.0)) throw std::invalid_argument("--resolution: expected > 0 N s");
    std::vector<StepTimeCell> step_times = parse_step_times(o.step_times);
    const std::vector<SweepStance> stances = expand_stances(o.stances);
    std::vector<std::string> names = expand_directions(o.directions);
    const unsigned jobs = resolve_jobs(o.jobs);
    if (!o.csv_path.empty()) check_writable(o.csv_path, "CSV file");
    if (!o.plot_path.empty()) {
      check_writable(o.plot_path, "plot file");
      plot_script("plot_push_sweep.py");  // a missing plot tool stops before the sweep
    }

    const PushExperiment e =
        o.experiment_path.empty() ? PushExperiment{} : load_push_experiment(o.experiment_path);
    // The bisection is on one push: later pushes would judge it too.
    const PushTiming timing = e.two_feet ? PushTiming::kAt : PushTiming::kAfterOneFoot;
    if (e.push_list && (e.pushes.size() != 1 || e.pushes[0].timing != timing)) {
      throw std::invalid_argument(o.experiment_path +
                                  ": experiment.pushes: found a pushes list, expected one push " +
                                  (e.two_feet ? "at at_s" : "after one-foot balance") +
                                  " for the sweep (several pushes run in icub-sil push-recovery)");
    }
    std::vector<std::unique_ptr<PushRunner>> snapshots;
    std::vector<StanceSetup> setups;
    for (const SweepStance s : stances) {
      snapshots.push_back(std::make_unique<PushRunner>(stance_experiment(e, s)));
      if (!snapshots.back()->run_setup(nullptr, nullptr)) {
        throw std::runtime_error(
            std::string("the ") + stance_name(s) + " set-up did not reach its push (" +
            (s == SweepStance::kTwoFeet ? "on two feet" : "after one-foot balance") +
            "): nothing to sweep");
      }
      setups.push_back({s, snapshots.back().get(), s == SweepStance::kRight ? -1.0 : 1.0});
    }
    SweepPlan plan =
        make_plan(std::move(setups), o, std::move(names), std::move(step_times), e.step_time_s);
    plan.two_feet_push_at_s = e.two_feet ? e.pushes[0].delay_s : kTwoFeetPushAt_s;
    std::unique_ptr<TempCsv> temp;
    std::string csv_path = o.csv_path;
    if (csv_path.empty() && !o.plot_path.empty()) {
      temp = std::make_unique<TempCsv>("icub-sil-push-sweep");
      csv_path = temp->path();
    }
    std::ofstream csv;
    if (!csv_path.empty()) {
      csv.open(csv_path, std::ios::binary | std::ios::trunc);
      if (!csv) throw std::runtime_error(csv_path + ": cannot open the CSV file for writing");
      csv << csv_header<SweepCsvRecord>() << '\n';
    }
    run_sweep(plan, jobs, o, out, csv, err, start);
    if (csv) {
      csv.close();
      if (!csv) throw std::runtime_error(csv_path + ": error while writing the CSV file");
    }
    if (!o.csv_path.empty()) out << "  CSV: " << o.csv_path << '\n';
    if (!o.plot_path.empty()) {
      const bool ok =
          run_plot_script(plot_script("plot_push_sweep.py"), csv_path, o.plot_path, kName, err);
      out << "  plot: " << (ok ? o.plot_path : std::string("skipped (see the warning)")) << '\n';
    }
    return 0;
  } catch (const std::exception& ex) {
    err << kName << ": error: " << ex.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
