// icub-sil: the project's main executable. Its default is the paper's push-recovery experiment in
// software-in-the-loop over CAN (SIL mode 1, lockstep, hil/sil/can_loop.hpp): `icub-sil` alone runs
// `icub-sil push-recovery` (two feet -> one foot on the left -> a push on the chest toward the
// right 1.35 s later -> a step chosen by the capture point -> rest on two feet) and accepts the
// push-recovery options before any subcommand.
//   icub-sil [push-recovery options]
//   icub-sil push-recovery [EXPERIMENT.yaml] [--model flip|lip] [--no-step] [--push-j0 F |
//            --push-impulse NS] [--step-time S] [--seed N] [--rate 1000|100] [--mass-spread S]
//            [--transport can|direct] [--candump FILE] [--csv FILE]
//            [--plot FILE.png] [--quiet]                  (hil/experiments/push_recovery_command.hpp)
//   icub-sil push-sweep [options]                         (hil/experiments/push_sweep_command.hpp)
//   icub-sil balance [--duration S] [--one-foot-at S] [--push-impulse NS | --push-j0 F]
//            [--push-at S] [--push-direction X Y] [--seed N] [--rate 1000|100] [--csv FILE]
//            [--every N] [--precision D] [--plot FILE.png] [--quiet]  (hil/experiments/balance_command.hpp)
//   icub-sil sim SCENARIO.yaml [--csv out.csv] [--duration S] [--every N] [--precision D] [--quiet]
//   icub-sil model-summary
//   icub-sil bus-load [TOPOLOGY.yaml] [--limit F] [--detail] [--json FILE]
//   (hil/apps/bus_load_command.hpp)
//   icub-sil preflight [TOPOLOGY.yaml] [--root DIR] [--min-txqueuelen N] [--cpu N] [--allow-root]
//            [--no-privileges] [--no-host]                 (hil/apps/preflight_command.hpp)
//   icub-sil interfaces [TOPOLOGY.yaml]
//   icub-sil timing [EXPERIMENT.yaml] [--repeat N] [--json FILE] [--realtime] [--no-clock]
//            [--quiet]                                        (hil/experiments/timing_command.hpp)
//   icub-sil faults [SCENARIO.yaml ...] [--experiment FILE] [--json FILE] [--quiet]
//            (hil/experiments/fault_matrix.hpp)
//   icub-sil print-config [--config FILE]                  (hil/apps/print_config_command.hpp)
//   icub-sil robot [--config FILE] [--topology FILE] [--allow-root] [--skip-preflight]
//            [--priority P] [--cpu N]
//            [--require-realtime] [--lenient] [--max-overruns N] [--deadline-ms D]
//            [--duration S] [--supported] [--csv FILE] [--csv-every N] [--candump FILE]
//            [--quiet]                                        (hil/apps/robot_command.hpp)
//   icub-sil sil [EXPERIMENT.yaml] [--mode paced|vcan|lockstep] [--session NAME] [--topology F]
//            [--keep-interfaces] [--read-at MS] [--start-delay S] [--max-duration S]
//            [--csv FILE] [--candump FILE] [--plant-csv FILE] [--timeout S] [--quiet]
//   icub-sil sil-plant | sil-controller [the same options]      (SIL modes 2-4, hil/sil/sil_modes.hpp)
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "hil/experiments/balance_command.hpp"
#include "hil/apps/bus_load_command.hpp"
#include "hil/experiments/fault_matrix.hpp"
#include "hil/apps/model_summary.hpp"
#include "hil/apps/preflight_command.hpp"
#include "hil/apps/print_config_command.hpp"
#include "hil/experiments/push_recovery_command.hpp"
#include "hil/experiments/push_sweep_command.hpp"
#include "hil/apps/robot_command.hpp"
#include "hil/sil/sil_modes.hpp"
#include "hil/experiments/sim_command.hpp"
#include "hil/experiments/timing_options.hpp"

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

// The push-recovery options on app (the subcommand, or the main app for the default run).
void add_push_recovery_options(CLI::App& app, icub::hil::PushRecoveryOptions& o, bool& quiet) {
  app.add_option("experiment", o.experiment_path,
                 "Experiment file (YAML, hil/experiments/push_experiment.hpp; default: the built-in paper "
                 "experiment, as hil/experiments/scenarios/paper_push_recovery.yaml)");
  app.add_option("--model", o.placement_model,
                 "Foot placement model: flip (eq. 8, refined every tick) or lip (eq. 7)")
      ->check(CLI::IsMember({"flip", "lip"}));
  app.add_flag("--no-step", o.no_step, "Stepping disabled: balancing alone");
  auto* j0 = app.add_option("--push-j0", o.push_j0_fraction,
                            "Push impulse as a fraction of J0 = m w0 r_max (the bound of "
                            "balancing alone)")
                 ->check(CLI::NonNegativeNumber);
  auto* impulse = app.add_option("--push-impulse", o.push_impulse_Ns, "Push impulse, N s")
                      ->check(CLI::NonNegativeNumber);
  impulse->excludes(j0);
  app.add_option("--step-time", o.step_time_s, "Step time T, s (0.2 .. 2)")
      ->check(CLI::Range(0.2, 2.0));
  app.add_option("--seed", o.seed, "Sensor noise seed")->check(CLI::NonNegativeNumber);
  app.add_option("--rate", o.rate_hz, "Controller rate, Hz: 1000 or 100 (the paper's)")
      ->check(CLI::IsMember({100, 1000}));
  app.add_option("--mass-spread", o.mass_spread,
                 "Model mismatch: every body's mass x U[1 - S, 1 + S] (seed --mass-seed)")
      ->check(CLI::Range(0.0, 0.49));
  app.add_option("--mass-seed", o.mass_seed, "Seed of the mass mismatch (default 42)");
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
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "iCub stepping push recovery: software-in-the-loop runner. Without a subcommand: the "
      "paper's push-recovery experiment around the simulator (`push-recovery`); its options "
      "apply."};
  app.require_subcommand(0, 1);
  icub::hil::PushRecoveryOptions default_options;
  bool default_quiet = false;
  add_push_recovery_options(app, default_options, default_quiet);

  icub::hil::PushRecoveryOptions push_options;
  bool push_quiet = false;
  auto* push = app.add_subcommand(
      "push-recovery",
      "The paper's push experiment: one foot, a push on the chest, a step (in process, no CAN)");
  add_push_recovery_options(*push, push_options, push_quiet);

  icub::hil::PushSweepOptions sweep_options;
  bool sweep_quiet = false;
  auto* sweep = app.add_subcommand(
      "push-sweep",
      "The largest push recovered per direction and step time, stepping on and off (bisection)");
  sweep->add_option("experiment", sweep_options.experiment_path,
                    "Experiment file for the set-up (default: the built-in paper experiment)");
  sweep
      ->add_option("--directions", sweep_options.directions,
                   "Push directions: lateral forward backward diagonal (default: all)")
      ->check(CLI::IsMember({"lateral", "forward", "backward", "diagonal"}));
  sweep
      ->add_option("--step-times", sweep_options.step_times_s,
                   "Step times, s (default 0.3 0.4 0.5 0.6)")
      ->check(CLI::Range(0.2, 2.0));
  sweep
      ->add_option("--resolution", sweep_options.resolution_Ns,
                   "Bisection resolution, N s (default 0.1)")
      ->check(CLI::PositiveNumber);
  sweep->add_option("--csv", sweep_options.csv_path, "Write the table to this CSV file");
  sweep->add_option("--plot", sweep_options.plot_path, "Plot the table to this PNG (matplotlib)");
  sweep->add_flag("--quiet", sweep_quiet, "No progress lines on stderr");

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

  icub::hil::BusLoadOptions bus_options;
  auto* bus = app.add_subcommand(
      "bus-load", "Worst-case load of every CAN bus of a topology; exit 1 above the limit");
  bus->add_option("topology", bus_options.topology_path,
                  "Topology file (YAML, firmware_if/topology.hpp; default: the built-in "
                  "firmware_if/topologies/icub_1khz.yaml)");
  bus->add_option("--limit", bus_options.limit,
                  "Load limit for every bus, a fraction (default: each bus's load_limit, 0.8)")
      ->check(CLI::Range(0.01, 1.0));
  bus->add_flag("--detail", bus_options.detail, "Every stream of every bus");
  bus->add_option("--json", bus_options.json_path, "Write the report as JSON to this file");

  icub::hil::PreflightCommandOptions pf;
  bool pf_no_privileges = false, pf_no_host = false;
  auto* preflight = app.add_subcommand(
      "preflight",
      "Pre-flight checks before `robot`: CAN interfaces (up, CAN, bitrate, txqueuelen), the "
      "real-time kernel and core, this process's privileges; exit 1 on an error");
  preflight->add_option("topology", pf.topology_path,
                        "Topology file (YAML; default: the built-in icub_1khz.yaml)");
  preflight->add_option("--root", pf.checks.root, "Read sysfs below this directory")
      ->capture_default_str();
  preflight->add_option("--min-txqueuelen", pf.checks.min_txqueuelen, "Warn below this txqueuelen")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  preflight
      ->add_option("--cpu", pf.checks.controller_cpu,
                   "The controller's core: check its isolation, governor and SMT sibling")
      ->check(CLI::NonNegativeNumber);
  preflight->add_flag("--allow-root", pf.privilege_options.allow_root, "Accept running as root");
  preflight->add_flag("--no-privileges", pf_no_privileges,
                      "Skip this process's user and capability checks (when run by hand)");
  preflight->add_flag("--no-host", pf_no_host, "Skip the kernel and core checks");

  icub::hil::InterfacesCommandOptions interfaces_options;
  auto* interfaces = app.add_subcommand(
      "interfaces", "Print `<interface> <bitrate>` per bus of a topology (toolchain/can-up.sh)");
  interfaces->add_option("topology", interfaces_options.topology_path,
                         "Topology file (YAML; default: the built-in icub_1khz.yaml)");

  icub::hil::RobotOptions robot_options;
  bool robot_quiet = false;
  auto* robot = app.add_subcommand(
      "robot",
      "Run the controller on the robot's CAN buses: privileges, pre-flight checks, the boards' "
      "start-up, real time; SIGINT/SIGTERM -> safe stop (docs/DEPLOYMENT.md)");
  robot->add_option("--topology", robot_options.topology_path,
                    "Topology file (YAML; default: the built-in icub_1khz.yaml)");
  robot->add_flag("--allow-root", robot_options.allow_root,
                  "Run as root (refused otherwise: run as the user icub with CAP_SYS_NICE and "
                  "CAP_IPC_LOCK)");
  robot->add_flag("--skip-preflight", robot_options.skip_preflight,
                  "Skip the interface checks (the privileges are always checked)");
  // The file's settings (--config) with these options' overrides: an option given replaces
  // the file's field (hil/apps/robot_command.hpp).
  robot->add_option("--config", robot_options.config_path,
                    "The robot configuration file (controller, startup, runner; "
                    "hil/runtime/robot.yaml; default: its values)");
  robot->add_option("--priority", robot_options.priority,
                    "SCHED_FIFO priority (runner.realtime.priority; default 80)")
      ->check(CLI::Range(1, 99));
  robot->add_option("--cpu", robot_options.cpu, "Pin the control thread to this core")
      ->check(CLI::NonNegativeNumber);
  robot->add_flag("--require-realtime", robot_options.require_realtime,
                  "Refuse to run without SCHED_FIFO and mlockall (default: warn)");
  robot->add_flag("--lenient", robot_options.lenient,
                  "Lenient overrun policy (count and skip; never on the robot)");
  robot
      ->add_option("--max-overruns", robot_options.max_consecutive_overruns,
                   "Strict policy: consecutive overruns tolerated (default 2)")
      ->check(CLI::NonNegativeNumber);
  robot
      ->add_option("--deadline-ms", robot_options.hard_deadline_ms,
                   "Strict policy: a period's work past this is a fault (0: none; default 0.9)")
      ->check(CLI::Range(0.0, 1.0));
  robot->add_option("--duration", robot_options.duration_s, "Safe stop after this long, s")
      ->check(CLI::PositiveNumber);
  robot->add_flag("--supported", robot_options.supported,
                  "The robot is on the crane: the shut-down idles the boards (otherwise they "
                  "are left holding position)");
  robot
      ->add_option("--startup", robot_options.startup,
                   "crane (default): the robot on the crane, feet free: homing in position mode, "
                   "F/T offset calibration, then lower it onto its feet; torque mode from "
                   "gravity compensation and the gain ramp (DESIGN.md section 7); standing: the "
                   "boards straight to torque mode")
      ->check(CLI::IsMember({"crane", "standing"}));
  robot
      ->add_option("--gain-ramp", robot_options.gain_ramp_s,
                   "The controller's gains ramp from 0 over this long, s (default 2)")
      ->check(CLI::Range(0.0, 30.0));
  robot->add_option("--csv", robot_options.csv_path, "State log (CSV, from the logger thread)");
  robot->add_option("--csv-every", robot_options.csv_every, "A state row every N periods (default 10)")
      ->check(CLI::Range(1, 1000000));
  robot->add_option("--candump", robot_options.candump_path,
                    "Every frame sent and received (candump -l)");
  robot->add_flag("--quiet", robot_quiet, "No progress lines on stderr");

  icub::hil::PrintConfigOptions print_config_options;
  auto* print_config = app.add_subcommand(
      "print-config",
      "Write the effective robot configuration (controller, startup, runner) as YAML");
  print_config->add_option("--config", print_config_options.config_path,
                           "The robot configuration file (default: the defaults)");

  icub::hil::FaultsOptions faults_options;
  bool faults_quiet = false;
  auto* faults = app.add_subcommand(
      "faults",
      "The fault matrix: each fault scenario injected into the paper's push over CAN "
      "(lockstep); detection latency, reaction, torques, recovery; exit 1 if a row fails");
  faults->add_option("scenarios", faults_options.scenario_paths,
                     "Fault scenario files (YAML, hil/sil/fault_scenario.hpp; default: every file of "
                     "hil/experiments/faults/)");
  faults->add_option("--experiment", faults_options.experiment_path,
                     "Experiment file (default: the built-in paper experiment)");
  faults->add_option("--json", faults_options.json_path, "Write the matrix as JSON to this file");
  faults->add_flag("--quiet", faults_quiet, "No progress lines on stderr");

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
  auto add_sil_options = [&](CLI::App& a, bool orchestrator) {
    a.add_option("experiment", sil_options.experiment_path,
                 "Experiment file (YAML; default: the built-in paper experiment)");
    a.add_option("--mode", sil_mode,
                 "paced: cross-process virtual buses in real time (mode 2); vcan: SocketCAN "
                 "vcan, paced (3); lockstep: SocketCAN vcan in lockstep (4)")
        ->check(CLI::IsMember({"paced", "vcan", "lockstep"}));
    a.add_option("--session", sil_options.session,
                 "Names the shared memory segments (/<session>-status, /<session>-<bus>)");
    a.add_option("--topology", sil_options.topology_path, "Topology file (default: built-in)");
    a.add_flag("--keep-interfaces", sil_options.keep_interfaces,
               "vcan modes: the topology's interface names instead of vcan0..vcan8");
    a.add_option("--read-at", sil_options.read_at_ms,
                 "The host's read, ms into the plant's period (default 0.7)");
    a.add_option("--start-delay", sil_options.start_delay_s,
                 "The first period this long after the plant is configured, s (default 1)")
        ->check(CLI::PositiveNumber);
    a.add_option("--max-duration", sil_options.max_duration_s,
                 "Simulated seconds at most (default: the experiment's max_duration_s)")
        ->check(CLI::PositiveNumber);
    a.add_option("--csv", sil_options.csv_path,
                 orchestrator ? "The controller's state CSV"
                              : "The state CSV (controller: the "
                                "runner's; plant: the truth)");
    a.add_option("--candump", sil_options.candump_path,
                 "The host's frames as a candump -l log (controller)");
    if (orchestrator) {
      a.add_option("--plant-csv", sil_options.plant_csv_path, "The plant's truth CSV");
      a.add_option("--timeout", sil_options.timeout_s, "Kill both after this long, s (600)");
    } else {
      a.add_option("--lockstep-fd", sil_options.lockstep_fd,
                   "lockstep: the socketpair end (passed by `icub-sil sil`)");
    }
    a.add_flag("--quiet", sil_quiet, "No progress lines on stderr");
  };
  auto* sil_cmd = app.add_subcommand(
      "sil", "SIL modes 2-4: the plant and the controller in two processes; exit 0 if recovered");
  add_sil_options(*sil_cmd, true);
  auto* sil_plant = app.add_subcommand("sil-plant", "SIL modes 2-4: the plant process");
  add_sil_options(*sil_plant, false);
  auto* sil_controller =
      app.add_subcommand("sil-controller", "SIL modes 2-4: the controller process");
  add_sil_options(*sil_controller, false);

  CLI11_PARSE(app, argc, argv);

  if (sil_cmd->parsed() || sil_plant->parsed() || sil_controller->parsed()) {
    sil_options.mode = sil_mode == "vcan"       ? icub::hil::SilMode::kVcan
                       : sil_mode == "lockstep" ? icub::hil::SilMode::kLockstep
                                                : icub::hil::SilMode::kPaced;
    sil_options.progress = !sil_quiet;
    if (sil_plant->parsed()) {
      sil_options.plant_csv_path = sil_options.csv_path;  // the plant's --csv is its truth
      return icub::hil::sil_plant_command(sil_options, std::cout, std::cerr);
    }
    if (sil_controller->parsed()) {
      return icub::hil::sil_controller_command(sil_options, std::cout, std::cerr);
    }
    return icub::hil::sil_command(sil_options, std::cout, std::cerr);
  }

  const bool default_run = app.get_subcommands().empty();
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
  if (preflight->parsed()) {
    pf.privileges = !pf_no_privileges;
    pf.host = !pf_no_host;
    return icub::hil::run_preflight(pf, std::cout, std::cerr);
  }
  if (timing->parsed()) return icub::hil::timing_command(timing_options, std::cout, std::cerr);
  if (faults->parsed()) {
    faults_options.progress = !faults_quiet;
    return icub::hil::faults_command(faults_options, std::cout, std::cerr);
  }
  if (print_config->parsed()) {
    return icub::hil::print_config_command(print_config_options, std::cout, std::cerr);
  }
  if (robot->parsed()) {
    robot_options.progress = !robot_quiet;
    return icub::hil::robot_command(robot_options, std::cout, std::cerr);
  }
  if (interfaces->parsed()) {
    return icub::hil::run_interfaces(interfaces_options, std::cout, std::cerr);
  }
  if (bus->parsed()) return icub::hil::bus_load_command(bus_options, std::cout, std::cerr);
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
    return icub::hil::push_sweep_command(sweep_options, std::cout, std::cerr);
  }
  if (push->parsed()) {
    push_options.progress = !push_quiet;
    return icub::hil::push_recovery_command(push_options, std::cout, std::cerr);
  }
  default_options.progress = !default_quiet;
  std::cout << "icub-sil: no subcommand: `icub-sil push-recovery` (the options given apply). "
               "`icub-sil --help` lists the subcommands.\n"
            << std::flush;
  return icub::hil::push_recovery_command(default_options, std::cout, std::cerr);
}
