#include "hil/experiments/push_recovery_command.hpp"

#include <fstream>
#include <memory>
#include <ostream>
#include <random>
#include <stdexcept>

#include "firmware_if/yaml_reader.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/run_files.hpp"

namespace icub::hil {

namespace {

PushExperiment experiment_of(const PushRecoveryOptions& o) {
  PushExperiment e =
      o.experiment_path.empty() ? PushExperiment{} : load_push_experiment(o.experiment_path);
  if (!o.placement_model.empty()) {
    if (o.placement_model == "flip") {
      e.placement_model = control::PlacementModel::kFlip;
    } else if (o.placement_model == "lip") {
      e.placement_model = control::PlacementModel::kLip;
    } else {
      throw std::invalid_argument("--model: expected flip or lip, found '" + o.placement_model +
                                  "'");
    }
  }
  if (o.no_step) e.stepping = false;
  if (o.push_j0_fraction >= 0.0 && o.push_impulse_Ns >= 0.0) {
    throw std::invalid_argument("--push-j0 and --push-impulse: give one of them");
  }
  if ((o.push_j0_fraction >= 0.0 || o.push_impulse_Ns >= 0.0) && e.pushes.size() > 1) {
    throw std::invalid_argument(
        std::string(o.push_j0_fraction >= 0.0 ? "--push-j0" : "--push-impulse") +
        ": the experiment has " + std::to_string(e.pushes.size()) +
        " pushes (experiment.pushes): give each one's impulse in the file");
  }
  if (o.push_j0_fraction >= 0.0) {
    e.pushes[0].j0_fraction = o.push_j0_fraction;
    e.pushes[0].impulse_Ns = 0.0;
  }
  if (o.push_impulse_Ns >= 0.0) {
    e.pushes[0].impulse_Ns = o.push_impulse_Ns;
    e.pushes[0].j0_fraction = 0.0;
  }
  if (o.step_time_s > 0.0) {
    if (o.step_time_s < 0.2 || o.step_time_s > 2.0)
      throw std::invalid_argument("--step-time: expected a step time in [0.2, 2] s");
    e.step_time_s = o.step_time_s;
  }
  if (o.rate_hz != 0) {
    if (o.rate_hz != 1000 && o.rate_hz != 100)
      throw std::invalid_argument("--rate: expected 1000 or 100 (Hz)");
    set_rate(e, o.rate_hz);
  }
  if (o.seed >= 0) e.scenario.sensors.seed = static_cast<std::uint64_t>(o.seed);
  if (o.mass_spread >= 0.0) {
    if (o.mass_spread >= 0.5)
      throw std::invalid_argument("--mass-spread: expected a number in [0, 0.5)");
    std::mt19937_64 rng(o.mass_seed);
    std::uniform_real_distribution<double> u(1.0 - o.mass_spread, 1.0 + o.mass_spread);
    for (double& m : e.scenario.mismatch.mass_scale) m *= u(rng);
  }
  return e;
}

}  // namespace

int push_recovery_command(const PushRecoveryOptions& o, std::ostream& out, std::ostream& err) {
  constexpr const char* kName = "icub-sil push-recovery";
  try {
    const PushExperiment e = experiment_of(o);
    PushRunOptions run;
    if (o.transport == "can" || (o.transport.empty() && e.rate_hz == 1000)) {
      run.transport = PushTransport::kCan;
    } else if (!o.transport.empty() && o.transport != "direct") {
      throw std::invalid_argument("--transport: expected can or direct, got '" + o.transport + "'");
    }
    if (o.startup == "crane") {
      if (run.transport != PushTransport::kCan) {
        throw std::invalid_argument("--startup crane needs the run over CAN (--transport can)");
      }
      run.crane_startup = true;
    } else if (!o.startup.empty() && o.startup != "standing") {
      throw std::invalid_argument("--startup: expected standing or crane, got '" + o.startup + "'");
    }
    if (!o.candump_path.empty() && run.transport != PushTransport::kCan) {
      throw std::invalid_argument("--candump needs the run over CAN (--transport can)");
    }
    if (o.print_config) {  // after every check of the options: what a run would be given
      out << experiment_yaml(e);
      return 0;
    }
    if (!o.csv_path.empty()) check_writable(o.csv_path, "CSV file");
    if (!o.plot_path.empty()) {
      check_writable(o.plot_path, "plot file");
      plot_script("plot_push_recovery.py");  // a missing plot tool stops before the run
    }
    std::unique_ptr<TempCsv> temp;
    std::string csv_path = o.csv_path;
    if (csv_path.empty() && !o.plot_path.empty()) {
      temp = std::make_unique<TempCsv>("icub-sil-push-recovery");
      csv_path = temp->path();
    }
    std::unique_ptr<std::ofstream> csv;
    if (!csv_path.empty()) {
      csv = std::make_unique<std::ofstream>(csv_path, std::ios::binary | std::ios::trunc);
      if (!*csv) throw std::runtime_error(csv_path + ": cannot open the CSV file for writing");
    }
    std::unique_ptr<std::ofstream> candump;
    if (!o.candump_path.empty()) {
      check_writable(o.candump_path, "candump log");
      candump = std::make_unique<std::ofstream>(o.candump_path, std::ios::binary | std::ios::trunc);
      if (!*candump) {
        throw std::runtime_error(o.candump_path + ": cannot open the candump log for writing");
      }
      run.candump = candump.get();
    }
    const PushResult r = run_push_experiment(e, csv.get(), o.progress ? &err : nullptr, run);
    if (candump) {
      candump->close();
      if (!*candump) throw std::runtime_error(o.candump_path + ": error while writing the log");
    }
    if (csv) {
      csv->close();
      if (!*csv) throw std::runtime_error(csv_path + ": error while writing the CSV file");
    }
    out << format_push_result(e, r);
    if (!o.csv_path.empty()) out << "  CSV: " << o.csv_path << " (" << r.rows << " rows)\n";
    if (!o.candump_path.empty()) {
      out << "  candump log: " << o.candump_path << " (" << r.can.frames << " frames"
          << (r.can.candump_lost > 0
                  ? ", the oldest " + std::to_string(r.can.candump_lost) + " overwritten"
                  : std::string())
          << ")\n";
    }
    if (!o.plot_path.empty()) {
      const bool ok =
          run_plot_script(plot_script("plot_push_recovery.py"), csv_path, o.plot_path, kName, err);
      out << "  plot: " << (ok ? o.plot_path : std::string("skipped (see the warning)")) << '\n';
    }
    std::string missed;
    if (e.push_list && push_missed(e, r, &missed) >= 0) {
      err << kName << ": error: " << missed << '\n';
      return 2;
    }
    if (r.diverged_s >= 0.0) {
      err << kName
          << ": error: the simulation diverged at t = " << yaml::format_number(r.diverged_s)
          << " s (" << sim::to_string(r.divergence) << ")\n";
      return 2;
    }
    return r.recovered ? 0 : 1;
  } catch (const std::exception& ex) {
    err << kName << ": error: " << ex.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
