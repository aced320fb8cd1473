// icub-sil: the simulation program; without a subcommand it prints its help. Its main experiment
// is `icub-sil push-recovery`, the paper's push in software-in-the-loop over CAN (SIL mode 1,
// lockstep, hil/sil/can_loop.hpp: two feet -> one foot on the left -> a push on the chest toward
// the right 1.35 s later -> a step chosen by the capture point -> rest on two feet). The robot's
// commands (run, preflight, interfaces, bus-load) are icub-controller's
// (hil/apps/icub_controller.cpp), which SIL modes 2 and 3 start. `--help` on each subcommand gives
// its options:
//   icub-sil --version
//   push-recovery [EXPERIMENT.yaml] [--model flip|lip] [--no-step]
//        [--push-j0 F | --push-impulse NS] [--step-time S] [--seed N] [--rate 1000|100]
//        [--mass-spread S] [--mass-seed N] [--transport can|direct] [--startup standing|crane]
//        [--candump FILE] [--csv FILE] [--plot FILE.png] [--quiet]
//                                                        (hil/experiments/push_recovery_command.hpp)
//   push-sweep [EXPERIMENT.yaml] [--stance ...|all] [--directions ...|all]
//        [--step-times ...|adaptive] [--resolution NS] [--jobs N] [--csv FILE] [--plot FILE.png]
//        [--quiet]
//                                                        (hil/experiments/push_sweep_command.hpp)
//   balance [--duration S] [--one-foot-at S] [--push-impulse NS | --push-j0 F] [--push-at S]
//        [--push-direction X Y] [--seed N] [--rate 1000|100] [--csv FILE] [--every N]
//        [--precision D] [--plot FILE.png] [--quiet]     (hil/experiments/balance_command.hpp)
//   sim SCENARIO.yaml [--csv FILE] [--duration S] [--every N] [--precision D] [--quiet]
//                                                        (hil/experiments/sim_command.hpp)
//   model-summary                                        (hil/apps/model_summary.hpp)
//   faults [SCENARIO.yaml ...] [--experiment FILE] [--json FILE] [--quiet] [--list]
//                                                        (hil/experiments/fault_matrix.hpp)
//   timing [EXPERIMENT.yaml] [--repeat N] [--json FILE] [--realtime] [--no-clock] [--quiet]
//                                                        (hil/experiments/timing_command.hpp)
//   sil [EXPERIMENT.yaml] [--mode paced|vcan|lockstep] [--session NAME] [--topology FILE]
//        [--keep-interfaces] [--read-at MS] [--time-scale S] [--strict-latency] [--start-delay S]
//        [--max-duration S] [--csv FILE] [--candump FILE] [--plant-csv FILE] [--timeout S]
//        [--quiet]
//   sil-plant | sil-controller [the same options]       (SIL modes 2-4, hil/sil/sil_modes.hpp)
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>
#include <unistd.h>
#include <vector>

#include <CLI/CLI.hpp>

#include "hil/apps/model_summary.hpp"
#include "hil/apps/program_version.hpp"
#include "hil/experiments/balance_command.hpp"
#include "hil/experiments/fault_matrix.hpp"
#include "hil/experiments/push_recovery_command.hpp"
#include "hil/experiments/push_sweep_command.hpp"
#include "hil/experiments/sim_command.hpp"
#include "hil/experiments/timing_options.hpp"
#include "hil/runtime/cli_checks.hpp"
#include "hil/sil/sil_modes.hpp"

namespace {

namespace cli = icub::cli;

// The balance subcommand's options.
void add_balance_options(CLI::App& app, icub::hil::BalanceOptions& o, bool& quiet) {
  app.add_option("--duration", o.duration_s,
                 "Simulated seconds (default 8, extended to judge a push that ends later)")
      ->check(cli::positive(3600.0, "s"));
  app.add_option("--one-foot-at", o.one_foot_at_s,
                 "Request one-foot balance at this time, s (negative: stay on two feet)")
      ->capture_default_str()
      ->check(cli::number_in(-3600.0, 3600.0, "s"));
  auto* impulse = app.add_option("--push-impulse", o.push_impulse_Ns,
                                 "Push impulse, N s (rectangular, 0.1 s, on the chest; 0: none)")
                      ->check(cli::non_negative(1000.0, "N s"));
  auto* j0 = app.add_option("--push-j0", o.push_j0_fraction,
                            "Push impulse as a fraction of J0 = m w0 r_max (m: total mass, w0 = "
                            "sqrt(g/z0), r_max = 0.02 m)")
                 ->check(cli::non_negative(100.0));
  impulse->excludes(j0);
  app.add_option("--push-at", o.push_at_s,
                 "Push start, s (default: 2 s after one-foot balance is reached, or at 2 s on "
                 "two feet)")
      ->check(cli::non_negative(3600.0, "s"));
  app.add_option("--push-direction", o.push_direction_xy,
                 "Push direction in the world's x y (default 0 -1: toward the robot's right)")
      ->check(cli::number_in(-1000.0, 1000.0));
  app.add_option("--seed", o.seed, "Sensor noise seed")->capture_default_str()->check(cli::seed());
  app.add_option("--rate", o.rate_hz, "Controller rate, Hz: 1000 (default) or 100 (the paper's)")
      ->check(cli::integer_of({100, 1000}, "Hz"));
  app.add_option("--csv", o.csv_path, "Write the log to this CSV file");
  app.add_option("--every", o.every, "Log every N controller periods (default 1)")
      ->check(cli::integer_in(1, 1000000));
  app.add_option("--precision", o.precision,
                 "Significant digits in the CSV (default 10; 17 is bit-exact)")
      ->check(cli::integer_in(1, 17));
  app.add_option("--plot", o.plot_path, "Plot the run to this PNG (python3 with matplotlib)");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// The push-recovery subcommand's options.
void add_push_recovery_options(CLI::App& app, icub::hil::PushRecoveryOptions& o, bool& quiet) {
  app.add_option(
      "experiment", o.experiment_path,
      "Experiment file (YAML, hil/experiments/push_experiment.hpp; default: the built-in paper "
      "experiment, as hil/experiments/scenarios/paper_push_recovery.yaml)");
  app.add_option("--model", o.placement_model,
                 "Foot placement model: flip (eq. 8, refined every tick) or lip (eq. 7)")
      ->check(CLI::IsMember({"flip", "lip"}));
  app.add_flag("--no-step", o.no_step, "Stepping disabled: balancing alone");
  auto* j0 = app.add_option("--push-j0", o.push_j0_fraction,
                            "Push impulse as a fraction of J0 = m w0 r_max (the bound of "
                            "balancing alone)")
                 ->check(cli::non_negative(100.0));
  auto* impulse = app.add_option("--push-impulse", o.push_impulse_Ns, "Push impulse, N s")
                      ->check(cli::non_negative(1000.0, "N s"));
  impulse->excludes(j0);
  app.add_option("--step-time", o.step_time_s, "Step time T, s (0.2 .. 2)")
      ->check(cli::number_in(0.2, 2.0, "s"));
  app.add_option("--seed", o.seed, "Sensor noise seed")
      ->check(cli::integer_in(0, std::numeric_limits<std::int64_t>::max()));
  app.add_option("--rate", o.rate_hz, "Controller rate, Hz: 1000 or 100 (the paper's)")
      ->check(cli::integer_of({100, 1000}, "Hz"));
  app.add_option("--mass-spread", o.mass_spread,
                 "Model mismatch: every body's mass x U[1 - S, 1 + S] (seed --mass-seed)")
      ->check(cli::number_in(0.0, 0.49));
  app.add_option("--mass-seed", o.mass_seed, "Seed of the mass mismatch (default 42)")
      ->check(cli::seed());
  app.add_option("--transport", o.transport,
                 "can: over the virtual CAN buses to the simulator's virtual boards, lockstep "
                 "(SIL mode 1; default at 1000 Hz); direct: the controller on the simulator's "
                 "sensor models (default at 100 Hz)")
      ->check(CLI::IsMember({"can", "direct"}));
  app.add_option("--candump", o.candump_path,
                 "Over CAN: write the buses' frames to this candump -l log (log2asc reads it)");
  app.add_option("--startup", o.startup,
                 "standing: the run starts on the ground (default); crane: over CAN, the robot's "
                 "start-up first (hanging on the crane, homing in position mode, F/T offset "
                 "calibration, lowering, torque mode from gravity compensation, gain ramp)")
      ->check(CLI::IsMember({"standing", "crane"}));
  app.add_option("--csv", o.csv_path, "Write the log to this CSV file");
  app.add_option("--plot", o.plot_path, "Plot the paper's figures to this PNG (matplotlib)");
  app.add_flag("--print-config", o.print_config,
               "Write the effective experiment (the file, its defaults and these options) as "
               "YAML and run nothing");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// A sweep's step time: a number in [0.2, 2] s or `adaptive`.
CLI::Validator step_time_or_adaptive() {
  const CLI::Validator number = cli::number_in(0.2, 2.0, "s");
  return CLI::Validator(
      [number](std::string& text) -> std::string {
        if (text == "adaptive") return std::string();
        std::string copy = text;
        return number(copy).empty()
                   ? std::string()
                   : "expected a number in [0.2, 2] s or adaptive, got '" + text + "'";
      },
      "in [0.2, 2] s, or adaptive");
}

// The push-sweep options on app.
void add_push_sweep_options(CLI::App& app, icub::hil::PushSweepOptions& o, bool& quiet) {
  app.add_option("experiment", o.experiment_path,
                 "Experiment file for the set-up (default: the built-in paper experiment)");
  std::vector<std::string> stances = icub::hil::push_sweep_stance_names();
  stances.emplace_back("all");
  app.add_option("--stance", o.stances,
                 "Stances, each once (comma- or space-separated), or all: left, right (one-foot "
                 "balance on that foot), two-feet (the push at 2 s on two feet). Default: left")
      ->delimiter(',')
      ->check(CLI::IsMember(stances));
  std::vector<std::string> names = icub::hil::push_sweep_direction_names();
  names.emplace_back("all");
  app.add_option("--directions", o.directions,
                 "Push directions, each once, or all (the eight). Relative to the swing foot: "
                 "lateral toward its side (-y on the left foot, +y on the right; -y on two feet), "
                 "inward toward the stance foot's, diagonal forward-lateral "
                 "(hil/experiments/push_sweep_command.hpp). Default: lateral forward backward "
                 "diagonal")
      ->delimiter(',')
      ->check(CLI::IsMember(names));
  app.add_option("--step-times", o.step_times,
                 "Step times, s, distinct, and adaptive (the step time chosen per step, nominal "
                 "0.55 s). Default: 0.3 0.4 0.5 0.55 0.6 adaptive")
      ->delimiter(',')
      ->check(step_time_or_adaptive());
  app.add_option("--resolution", o.resolution_Ns,
                 "Resolution, N s (default 0.1): pushes in max(0.5, this) N s steps up to the "
                 "first not recovered, then a bisection to this")
      ->check(cli::positive(100.0, "N s"));
  app.add_option("--jobs", o.jobs,
                 "Cells run at once, on as many threads (default: one per core; 1: serial); the "
                 "output is the same for any value")
      ->check(cli::integer_in(1, 1024));
  app.add_option("--csv", o.csv_path, "Write the table to this CSV file");
  app.add_option("--plot", o.plot_path, "Plot the table to this PNG (matplotlib)");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// Progress lines kept short in a CI log: CI=true and stderr not a terminal.
bool short_progress_lines() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true" && isatty(STDERR_FILENO) == 0;
}

// The sim options on app.
void add_sim_options(CLI::App& app, icub::hil::SimCommandOptions& o, bool& quiet) {
  app.add_option("scenario", o.scenario_path, "Scenario file (YAML)")->required();
  app.add_option("--csv", o.csv_path, "Write the log to this CSV file");
  app.add_option("--duration", o.duration_s,
                 "Simulated seconds (default: the scenario's duration_s)")
      ->check(cli::positive(3600.0, "s"));
  app.add_option("--every", o.every, "Log every N controller periods (default 1)")
      ->check(cli::integer_in(1, 1000000));
  app.add_option("--precision", o.precision,
                 "Significant digits in the CSV (default 10; 17 is bit-exact)")
      ->check(cli::integer_in(1, 17));
  app.add_flag("--print-config", o.print_config,
               "Write the effective scenario (the file, its defaults and --duration) as YAML and "
               "run nothing");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// The faults options on app.
void add_faults_options(CLI::App& app, icub::hil::FaultsOptions& o, bool& quiet) {
  app.add_option("scenarios", o.scenario_paths,
                 "Fault scenario files (YAML, hil/sil/fault_scenario.hpp; default: every file of "
                 "hil/experiments/faults/)");
  app.add_option("--experiment", o.experiment_path,
                 "Experiment file (default: the built-in paper experiment)");
  app.add_option("--json", o.json_path, "Write the matrix as JSON to this file");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
  app.add_flag("--list", o.list,
               "Read the scenarios and print `<name> <fault> <file>` per line; run nothing");
}

// The options of sil (orchestrator), sil-plant and sil-controller on app: one SilOptions, whichever
// subcommand is given.
void add_sil_options(CLI::App& a, icub::hil::SilOptions& o, std::string& mode, bool& quiet,
                     bool orchestrator) {
  a.add_option("experiment", o.experiment_path,
               "Experiment file (YAML; default: the built-in paper experiment)");
  a.add_option("--mode", mode,
               "paced: cross-process virtual buses in real time (mode 2); vcan: SocketCAN "
               "vcan, paced (3); lockstep: SocketCAN vcan in lockstep (4)")
      ->check(CLI::IsMember({"paced", "vcan", "lockstep"}));
  a.add_option("--session", o.session,
               "Names the shared memory segments (/<session>-supervisor, /<session>-<bus>)");
  a.add_option("--topology", o.topology_path, "Topology file (default: built-in)");
  a.add_flag("--keep-interfaces", o.keep_interfaces,
             "vcan modes: the topology's interface names instead of vcan0..vcan8");
  a.add_option("--read-at", o.read_at_ms,
               "The host's read, ms into the plant's period (default 0.7)")
      ->check(cli::non_negative(1000.0, "ms"));
  a.add_option("--time-scale", o.time_scale,
               "Paced modes: wall-clock time per simulated time, >= 1 (a host slower than "
               "real time); the controller's period and logical latencies are unchanged")
      ->check(cli::number_in(1.0, 1000.0));
  a.add_flag("--strict-latency", o.strict_latency,
             "Paced: fail if a controller cycle ended after its period (its setpoints a period "
             "late); deadline misses are reported");
  a.add_option("--start-delay", o.start_delay_s,
               "The first period this long after the plant is configured, s (default 1)")
      ->check(cli::positive(60.0, "s"));
  a.add_option("--max-duration", o.max_duration_s,
               "Simulated seconds at most (default: the experiment's max_duration_s)")
      ->check(cli::positive(3600.0, "s"));
  a.add_option("--csv", o.csv_path,
               orchestrator ? "The controller's state CSV"
                            : "The state CSV (controller: the "
                              "runner's; plant: the truth)");
  a.add_option("--candump", o.candump_path, "The host's frames as a candump -l log (controller)");
  if (orchestrator) {
    a.add_option("--plant-csv", o.plant_csv_path, "The plant's truth CSV");
    a.add_option("--timeout", o.timeout_s,
                 "Stop both after this long, s (600; SIGTERM, SIGKILL 5 s later)")
        ->check(cli::positive(1e6, "s"));
  } else {
    a.add_option("--lockstep-fd", o.lockstep_fd,
                 "lockstep: the socketpair end (passed by `icub-sil sil`)")
        ->check(cli::integer_in(0, 1048576));
  }
  a.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// sil, sil-plant or sil-controller, as parsed.
int run_sil(icub::hil::SilOptions& o, const std::string& mode, bool quiet, bool plant,
            bool controller) {
  o.mode = mode == "vcan"       ? icub::hil::SilMode::kVcan
           : mode == "lockstep" ? icub::hil::SilMode::kLockstep
                                : icub::hil::SilMode::kPaced;
  o.progress = !quiet;
  if (plant) {
    o.plant_csv_path = o.csv_path;  // the plant's --csv is its truth
    return icub::hil::sil_plant_command(o, std::cout, std::cerr);
  }
  if (controller) return icub::hil::sil_controller_command(o, std::cout, std::cerr);
  return icub::hil::sil_command(o, std::cout, std::cerr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "icub-sil: the iCub push-recovery controller in simulation (software in the loop). The "
      "robot's own program is icub-controller."};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", icub::hil::program_version("icub-sil"),
                       "Print the version and exit");

  icub::hil::PushRecoveryOptions push_options;
  bool push_quiet = false;
  auto* push = app.add_subcommand(
      "push-recovery",
      "The paper's push experiment: one foot, a push on the chest, a step (over CAN, SIL mode 1, "
      "by default; --transport direct: in process, no CAN)");
  add_push_recovery_options(*push, push_options, push_quiet);

  icub::hil::PushSweepOptions sweep_options;
  bool sweep_quiet = false;
  auto* sweep = app.add_subcommand(
      "push-sweep",
      "The largest push recovered per stance, direction and step time, stepping on and off");
  add_push_sweep_options(*sweep, sweep_options, sweep_quiet);

  icub::hil::BalanceOptions balance_options;
  bool balance_quiet = false;
  auto* balance = app.add_subcommand(
      "balance", "Run the balancing controller around the simulator (in process, no CAN)");
  add_balance_options(*balance, balance_options, balance_quiet);

  icub::hil::SimCommandOptions sim_options;
  auto* sim = app.add_subcommand(
      "sim", "Run a simulator scenario (sim/scenarios/*.yaml) with the PD posture hold");
  bool sim_quiet = false;
  add_sim_options(*sim, sim_options, sim_quiet);

  auto* summary = app.add_subcommand("model-summary", "Print the compiled-in model");

  icub::hil::FaultsOptions faults_options;
  bool faults_quiet = false;
  auto* faults = app.add_subcommand(
      "faults",
      "The fault matrix: each fault scenario injected into the paper's push over CAN "
      "(lockstep); detection latency, reaction, torques, recovery, and the outcome judged after "
      "the stop (standing, fell, not capturable); exit 1 if a row fails");
  add_faults_options(*faults, faults_options, faults_quiet);

  icub::hil::TimingOptions timing_options;
  auto* timing = app.add_subcommand(
      "timing",
      "Timing budget over CAN (SIL mode 1): per-phase p50/p99/p99.9/max, sensor-to-setpoint "
      "latency with the modelled wire time, deadline misses; table and JSON (reports only)");
  icub::hil::add_timing_options(*timing, timing_options);
  // SIL modes 2-4 (hil/sil/sil_modes.hpp): `sil` starts the two processes, `sil-plant` and
  // `sil-controller` are they.
  icub::hil::SilOptions sil_options;
  std::string sil_mode = "paced";
  bool sil_quiet = false;
  auto* sil_cmd = app.add_subcommand(
      "sil", "SIL modes 2-4: the plant and the controller in two processes; exit 0 if recovered");
  add_sil_options(*sil_cmd, sil_options, sil_mode, sil_quiet, true);
  auto* sil_plant = app.add_subcommand("sil-plant", "SIL modes 2-4: the plant process alone");
  add_sil_options(*sil_plant, sil_options, sil_mode, sil_quiet, false);
  auto* sil_controller =
      app.add_subcommand("sil-controller",
                         "SIL mode 4: the lockstep controller process (modes 2 and 3 run "
                         "icub-controller)");
  add_sil_options(*sil_controller, sil_options, sil_mode, sil_quiet, false);

  cli::check_files_of_every_subcommand(app);
  CLI11_PARSE(app, argc, argv);

  if (sil_cmd->parsed() || sil_plant->parsed() || sil_controller->parsed()) {
    return run_sil(sil_options, sil_mode, sil_quiet, sil_plant->parsed(), sil_controller->parsed());
  }

  if (summary->parsed()) return icub::hil::print_model_summary(std::cout);
  if (timing->parsed()) return icub::hil::timing_command(timing_options, std::cout, std::cerr);
  if (faults->parsed()) {
    faults_options.progress = !faults_quiet;
    return icub::hil::faults_command(faults_options, std::cout, std::cerr);
  }
  if (sim->parsed()) {
    sim_options.progress = !sim_quiet;
    return icub::hil::sim_command(sim_options, std::cout, std::cerr);
  }
  if (balance->parsed()) {
    balance_options.progress = !balance_quiet;
    return icub::hil::balance_command(balance_options, std::cout, std::cerr);
  }
  if (sweep->parsed()) {
    sweep_options.progress = !sweep_quiet;
    sweep_options.short_progress = short_progress_lines();
    return icub::hil::push_sweep_command(sweep_options, std::cout, std::cerr);
  }
  if (push->parsed()) {
    push_options.progress = !push_quiet;
    return icub::hil::push_recovery_command(push_options, std::cout, std::cerr);
  }
  std::cout << app.help();  // no subcommand: what there is to run
  return 0;
}
