// icub-sil: the project's main executable. Until the push-recovery SIL over CAN exists [M6], its
// default is the balancing controller around the simulator in one process: `icub-sil` alone runs
// `icub-sil balance --push-j0 0.5` (moves onto the left foot from 0.5 s, a push of half the
// balancing bound J0 on the chest toward the right 2 s after one-foot balance is reached) and
// accepts the balance options before any subcommand.
//   icub-sil [balance options]
//   icub-sil balance [--duration S] [--one-foot-at S] [--push-impulse NS | --push-j0 F]
//            [--push-at S] [--push-direction X Y] [--seed N] [--rate 1000|100] [--csv FILE]
//            [--every N]
//            [--precision D] [--plot FILE.png] [--quiet]      (hil/balance_command.hpp)
//   icub-sil sim SCENARIO.yaml [--csv out.csv] [--duration S] [--every N] [--precision D] [--quiet]
//   icub-sil model-summary
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "hil/balance_command.hpp"
#include "hil/model_summary.hpp"
#include "hil/sim_command.hpp"

namespace {

// The balance options on app (the subcommand, or the main app for the default run).
void add_balance_options(CLI::App& app, icub::hil::BalanceOptions& o, bool& quiet) {
  app.add_option("--duration", o.duration_s,
                 "Simulated seconds (default 8, extended to judge a push that ends later)")
      ->check(CLI::PositiveNumber);
  app.add_option("--one-foot-at", o.one_foot_at_s,
                 "Request one-foot balance at this time, s (negative: stay on two feet)")
      ->capture_default_str();
  auto* impulse = app.add_option("--push-impulse", o.push_impulse_Ns,
                                 "Push impulse, N s (rectangular, 0.1 s, on the chest; 0: none)")
                      ->check(CLI::NonNegativeNumber);
  auto* j0 = app.add_option("--push-j0", o.push_j0_fraction,
                            "Push impulse as a fraction of J0 = m w0 r_max (m: total mass, w0 = "
                            "sqrt(g/z0), r_max = 0.02 m)")
                 ->check(CLI::NonNegativeNumber);
  impulse->excludes(j0);
  app.add_option("--push-at", o.push_at_s,
                 "Push start, s (default: 2 s after one-foot balance is reached, or at 2 s on "
                 "two feet)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--push-direction", o.push_direction_xy,
                 "Push direction in the world's x y (default 0 -1: toward the robot's right)");
  app.add_option("--seed", o.seed, "Sensor noise seed")->capture_default_str();
  app.add_option("--rate", o.rate_hz, "Controller rate, Hz: 1000 (default) or 100 (the paper's)")
      ->check(CLI::IsMember({100, 1000}));
  app.add_option("--csv", o.csv_path, "Write the log to this CSV file");
  app.add_option("--every", o.every, "Log every N controller periods (default 1)")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--precision", o.precision,
                 "Significant digits in the CSV (default 10; 17 is bit-exact)")
      ->check(CLI::Range(1, 17));
  app.add_option("--plot", o.plot_path, "Plot the run to this PNG (python3 with matplotlib)");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// What the default run does, with the options given: printed before it starts.
std::string describe_default_run(const icub::hil::BalanceOptions& o) {
  char buf[256];
  std::string s =
      "icub-sil: no subcommand: `icub-sil balance --push-j0 0.5` (the options given apply): the "
      "balancing controller around the simulated iCub, in process, no CAN. It stands on two feet";
  if (o.one_foot_at_s >= 0.0) {
    std::snprintf(buf, sizeof buf, ", moves onto the left foot from %.2f s", o.one_foot_at_s);
    s += buf;
  }
  if (o.push_impulse_Ns > 0.0 || o.push_j0_fraction > 0.0) {
    if (o.push_j0_fraction > 0.0) {
      std::snprintf(buf, sizeof buf,
                    " and takes a push of %.2f J0 (J0 = m w0 r_max, the bound of "
                    "balancing without a step)",
                    o.push_j0_fraction);
    } else {
      std::snprintf(buf, sizeof buf, " and takes a push of %.3f N s", o.push_impulse_Ns);
    }
    s += buf;
    std::snprintf(buf, sizeof buf, " on the chest toward (%+.2f, %+.2f)", o.push_direction_xy[0],
                  o.push_direction_xy[1]);
    s += buf;
    if (o.push_direction_xy[0] == 0.0 && o.push_direction_xy[1] < 0.0) s += " (its right)";
    if (o.push_at_s >= 0.0) {
      std::snprintf(buf, sizeof buf, " at %.3f s", o.push_at_s);
      s += buf;
    } else {
      s += o.one_foot_at_s >= 0.0 ? ", 2 s after reaching one-foot balance" : " at 2 s";
    }
  }
  s += ". `icub-sil --help`: the options and the subcommands balance, sim, model-summary.";
  // Wrapped at 100 columns, continuation lines indented.
  std::string out, line;
  std::size_t start = 0;
  while (start < s.size()) {
    std::size_t end = s.find(' ', start);
    if (end == std::string::npos) end = s.size();
    if (!line.empty() && line.size() + end - start > 98) {
      out += line + '\n';
      line = "  ";
    } else if (!line.empty()) {
      line += ' ';
    }
    line.append(s, start, end - start);
    start = end + 1;
  }
  return out + line + '\n';
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "iCub stepping push recovery: software-in-the-loop runner. Without a subcommand: the "
      "balancing controller around the simulator, onto the left foot, pushed with 0.5 J0 "
      "(`balance --push-j0 0.5`); the balance options apply."};
  app.require_subcommand(0, 1);

  // The default run: `balance` with a push of half the balancing bound.
  icub::hil::BalanceOptions default_options;
  default_options.push_j0_fraction = 0.5;
  bool default_quiet = false;
  add_balance_options(app, default_options, default_quiet);

  icub::hil::BalanceOptions balance_options;
  bool balance_quiet = false;
  auto* balance = app.add_subcommand(
      "balance", "Run the balancing controller around the simulator (in process, no CAN)");
  add_balance_options(*balance, balance_options, balance_quiet);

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
  bool sim_quiet = false;
  sim->add_flag("--quiet", sim_quiet, "No progress lines on stderr");

  auto* summary = app.add_subcommand("model-summary", "Print the compiled-in model");

  CLI11_PARSE(app, argc, argv);
  const bool default_run = !balance->parsed() && !sim->parsed() && !summary->parsed();
  if (!default_run) {
    // The main app's options belong to the default run only.
    for (const CLI::Option* opt : app.get_options()) {
      if (opt->count() > 0 && opt->get_name() != "--help") {
        std::cerr << "icub-sil: error: " << opt->get_name()
                  << " before a subcommand applies to the default run only; put it after the "
                     "subcommand\n";
        return 2;
      }
    }
  }
  if (summary->parsed()) return icub::hil::print_model_summary(std::cout);
  if (sim->parsed()) {
    sim_options.progress = !sim_quiet;
    return icub::hil::sim_command(sim_options, std::cout, std::cerr);
  }
  if (balance->parsed()) {
    balance_options.progress = !balance_quiet;
    return icub::hil::balance_command(balance_options, std::cout, std::cerr);
  }
  // An explicit push size replaces the default one.
  if (app.get_option("--push-impulse")->count() > 0) default_options.push_j0_fraction = 0.0;
  default_options.progress = !default_quiet;
  std::cout << describe_default_run(default_options) << std::flush;
  return icub::hil::balance_command(default_options, std::cout, std::cerr);
}
