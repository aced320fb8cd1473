// icub-sil: the project's main executable. Without a subcommand it prints the model summary; the
// SIL push recovery demo replaces that default once the controller exists.
//   icub-sil [model-summary]
//   icub-sil sim SCENARIO.yaml [--csv out.csv] [--duration S] [--every N] [--precision D] [--quiet]
#include <iostream>

#include <CLI/CLI.hpp>

#include "hil/model_summary.hpp"
#include "hil/sim_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"iCub stepping push recovery: software-in-the-loop runner"};
  app.require_subcommand(0, 1);
  app.add_subcommand("model-summary", "Print the compiled-in model (default)");

  icub::hil::SimCommandOptions sim_options;
  auto* sim = app.add_subcommand(
      "sim", "Run a simulator scenario (sim/scenarios/*.yaml) with the PD posture hold");
  sim->add_option("scenario", sim_options.scenario_path, "Scenario file (YAML)")->required();
  sim->add_option("--csv", sim_options.csv_path, "Write the log to this CSV file");
  sim->add_option("--duration", sim_options.duration_s,
                  "Simulated seconds (default: the scenario's duration_s)")
      ->check(CLI::PositiveNumber);
  sim->add_option("--every", sim_options.every, "Log every N controller periods (default 1)")
      ->check(CLI::Range(1, 1000000));
  sim->add_option("--precision", sim_options.precision,
                  "Significant digits in the CSV (default 10; 17 is bit-exact)")
      ->check(CLI::Range(1, 17));
  bool quiet = false;
  sim->add_flag("--quiet", quiet, "No progress lines on stderr");

  CLI11_PARSE(app, argc, argv);
  if (sim->parsed()) {
    sim_options.progress = !quiet;
    return icub::hil::sim_command(sim_options, std::cout, std::cerr);
  }
  return icub::hil::print_model_summary(std::cout);
}
