#include "hil/experiments/push_sweep_command.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>

#include "hil/experiments/push_runner.hpp"
#include "hil/experiments/run_files.hpp"
#include "hil/runtime/csv_columns.hpp"

namespace icub::hil {
namespace {

std::array<double, 2> direction_of(const std::string& name) {
  const double s = std::sqrt(0.5);
  if (name == "lateral") return {0.0, -1.0};
  if (name == "forward") return {1.0, 0.0};
  if (name == "backward") return {-1.0, 0.0};
  if (name == "diagonal") return {s, -s};
  throw std::invalid_argument("--directions: unknown direction '" + name +
                              "', expected lateral, forward, backward or diagonal");
}

struct Limit {
  double recovered_Ns = 0.0;  // largest impulse recovered
  double failed_Ns = 0.0;     // smallest impulse tried that was not
  int trials = 0;
};

// Bisection on [0, hi]: recovered(lo) holds (0: no push), recovered(hi) is tested first.
Limit bisect(const PushRunner& snapshot, bool stepping, double step_time_s, std::array<double, 2> d,
             double hi, double resolution) {
  auto recovered = [&](double impulse) {
    auto run = std::make_unique<PushRunner>(snapshot);
    run->set_stepping(stepping, control::PlacementModel::kFlip, step_time_s);
    return run->run_push(impulse, d, nullptr, nullptr).recovered;
  };
  Limit l;
  double lo = 0.0;
  ++l.trials;
  if (recovered(hi)) {
    l.recovered_Ns = hi;
    l.failed_Ns = std::numeric_limits<double>::quiet_NaN();
    return l;
  }
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    ++l.trials;
    (recovered(mid) ? lo : hi) = mid;
  }
  l.recovered_Ns = lo;
  l.failed_Ns = hi;
  return l;
}

// One row of the sweep's CSV: a direction and step time, stepping off (balancing alone) or on.
struct SweepCsvRecord {
  std::string direction;
  double dx = 0.0, dy = 0.0;  // the push's direction, world
  double step_time_s = 0.0;
  int stepping = 0;
  Limit limit;
  double j0_Ns = 0.0, j1_Ns = 0.0;  // the bounds (J1 NaN without stepping)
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
}

void write_row(std::ostream& csv, const SweepCsvRecord& r) {
  CsvStreamWriter w(csv);
  visit_columns(w, r);
  csv << '\n';
}

}  // namespace

int push_sweep_command(const PushSweepOptions& o, std::ostream& out, std::ostream& err) {
  constexpr const char* kName = "icub-sil push-sweep";
  try {
    if (!(o.resolution_Ns > 0.0)) throw std::invalid_argument("--resolution: expected > 0 N s");
    for (double T : o.step_times_s) {
      if (!(T >= 0.2 && T <= 2.0))
        throw std::invalid_argument("--step-times: expected values in [0.2, 2] s");
    }
    std::vector<std::array<double, 2>> dirs;
    for (const std::string& n : o.directions) dirs.push_back(direction_of(n));
    if (!o.csv_path.empty()) check_writable(o.csv_path, "CSV file");
    if (!o.plot_path.empty()) {
      check_writable(o.plot_path, "plot file");
      plot_script("plot_push_sweep.py");  // a missing plot tool stops before the sweep
    }

    const PushExperiment e =
        o.experiment_path.empty() ? PushExperiment{} : load_push_experiment(o.experiment_path);
    // The bisection is on one push from one-foot balance: later pushes would judge it too.
    if (e.push_list && (e.pushes.size() != 1 || e.pushes[0].timing != PushTiming::kAfterOneFoot)) {
      throw std::invalid_argument(o.experiment_path +
                                  ": experiment.pushes: found a pushes list, expected one push "
                                  "after one-foot balance for the sweep (several pushes run in "
                                  "icub-sil push-recovery)");
    }
    auto snapshot = std::make_unique<PushRunner>(e);
    if (!snapshot->run_setup(nullptr, nullptr)) {
      throw std::runtime_error("the set-up did not reach one-foot balance: nothing to sweep");
    }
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
    char buf[256];
    out << "push sweep from one-foot balance (FLIP, bisection to " << o.resolution_Ns
        << " N s; J0, J1: docs/design.md, targets)\n";
    out << "direction  T (s)  balancing alone (N s)  stepping (N s)    J0     J1   step/alone  "
           "step/J1\n";
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      const std::array<double, 2> d = dirs[k];
      double r_max = 0.0, j0 = 0.0, j1 = 0.0;
      snapshot->bounds(d, r_max, j0, j1);
      // The bisection's upper end: J1 for an instantaneous step, above anything one step takes.
      const double hi =
          j0 / r_max *
          (r_max + snapshot->loop().controller().config().step.limits.max_step_length_m);
      const Limit off = bisect(*snapshot, false, e.step_time_s, d, hi, o.resolution_Ns);
      if (csv) {
        write_row(csv, {o.directions[k], d[0], d[1], e.step_time_s, 0, off, j0,
                        std::numeric_limits<double>::quiet_NaN()});
      }
      for (double T : o.step_times_s) {
        auto at_T = std::make_unique<PushRunner>(*snapshot);
        at_T->set_stepping(true, control::PlacementModel::kFlip, T);
        at_T->bounds(d, r_max, j0, j1);
        const Limit on = bisect(*at_T, true, T, d, hi, o.resolution_Ns);
        std::snprintf(buf, sizeof buf, "%-9s  %5.2f  %21.2f  %14.2f  %5.2f  %5.2f  %10.2f  %7.2f\n",
                      o.directions[k].c_str(), T, off.recovered_Ns, on.recovered_Ns, j0, j1,
                      off.recovered_Ns > 0.0 ? on.recovered_Ns / off.recovered_Ns
                                             : std::numeric_limits<double>::quiet_NaN(),
                      on.recovered_Ns / j1);
        out << buf << std::flush;
        if (o.progress) {
          err << "[push-sweep] " << o.directions[k] << " T " << T
              << " s: " << on.trials + off.trials << " trials\n";
        }
        if (csv) write_row(csv, {o.directions[k], d[0], d[1], T, 1, on, j0, j1});
      }
    }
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
