// icub-controller: the controller on the robot's control PC. It links no simulator and no fault
// injection (the test apps.controller_program_has_no_simulation checks its symbols); the
// software-in-the-loop modes run this same program against a simulated plant.
//   icub-controller run [--config FILE] [--topology FILE] [options]
//                                         the controller on the topology's buses
//   icub-controller print-config [--config FILE]   the effective robot configuration as YAML
//   icub-controller preflight [TOPOLOGY.yaml] [options]
//   icub-controller interfaces [TOPOLOGY.yaml]
//   icub-controller bus-load [TOPOLOGY.yaml] [--limit F] [--detail] [--json FILE]
//   icub-controller --version
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "hil/apps/bus_load_command.hpp"
#include "hil/apps/preflight_command.hpp"
#include "hil/apps/print_config_command.hpp"
#include "hil/apps/program_version.hpp"
#include "hil/apps/robot_command.hpp"
#include "hil/runtime/cli_checks.hpp"

namespace {

namespace cli = icub::cli;

// The run options on app: the robot configuration file and the options that override it.
void add_run_options(CLI::App& app, icub::hil::RobotOptions& o, bool& quiet) {
  app.add_option("--topology", o.topology_path,
                 "Topology file (YAML; default: the built-in icub_1khz.yaml)");
  app.add_flag("--allow-root", o.allow_root,
               "Run as root (refused otherwise: run as the user icub, as icub-controller.service "
               "does)");
  app.add_flag("--skip-preflight", o.skip_preflight,
               "Skip the interface checks (the privileges are always checked)");
  // The file's settings (--config) with these options' overrides: an option given replaces the
  // file's field (hil/apps/robot_command.hpp).
  app.add_option("--config", o.config_path,
                 "The robot configuration file (controller, startup, runner; "
                 "hil/runtime/robot.yaml; default: its values)");
  app.add_option("--priority", o.priority,
                 "SCHED_FIFO priority (runner.realtime.priority; default 80)")
      ->check(cli::integer_in(1, 99));
  app.add_option("--cpu", o.cpu, "Pin the control thread to this core")
      ->check(cli::integer_in(0, 4095));
  app.add_flag("--require-realtime", o.require_realtime,
               "Refuse to run without SCHED_FIFO and mlockall (default: warn)");
  app.add_flag("--lenient", o.lenient,
               "Lenient overrun policy (count and skip; never on the robot)");
  app.add_option("--max-overruns", o.max_consecutive_overruns,
                 "Strict policy: consecutive overruns tolerated (default 2)")
      ->check(cli::integer_in(0, 1000000));
  app.add_option("--deadline-ms", o.hard_deadline_ms,
                 "Strict policy: a period's work past this is a fault (0: none; default 0.9; "
                 "below the period)")
      ->check(cli::non_negative(1000.0, "ms"));
  app.add_option("--duration", o.duration_s, "Safe stop after this long, s")
      ->check(cli::positive(1e7, "s"));
  app.add_flag("--supported", o.supported,
               "The robot is on the crane: the shut-down idles the boards (otherwise they "
               "are left holding position)");
  CLI::Option* supervisor =
      app.add_option("--supervisor", o.supervisor,
                     "Follow a supervisor on this host: the name of its shared-memory segment "
                     "(its time grid, requests and the controller's status; "
                     "hil/runtime/supervisor_link.hpp)");
  app.add_option("--sync-offset-ms", o.sync_offset_ms,
                 "With --supervisor: the controller's period starts this long into the "
                 "supervisor's")
      ->needs(supervisor)
      ->capture_default_str()
      ->check(cli::non_negative(1000.0, "ms"));
  app.add_option("--time-scale", o.time_scale,
                 "Wall-clock time per controller time, >= 1 (an emulated host slower than "
                 "real time; runner.time_scale, default 1); refused unless every bus is vcan "
                 "or shared memory")
      ->check(cli::number_in(1.0, 1000.0));
  app.add_option("--startup", o.startup,
                 "crane: the robot on the crane, feet free: homing in position mode, F/T "
                 "offset calibration, then lower it onto its feet; torque mode from gravity "
                 "compensation and the gain ramp (docs/DEPLOYMENT.md); standing: the boards "
                 "straight to torque mode (default: crane)")
      ->check(CLI::IsMember({"crane", "standing"}));
  app.add_option("--gain-ramp", o.gain_ramp_s,
                 "The controller's gains ramp from 0 over this long, s "
                 "(controller.gain_ramp_s; default 2)")
      ->check(cli::non_negative(30.0, "s"));
  app.add_option("--csv", o.csv_path, "State log (CSV, from the logger thread)");
  app.add_option("--csv-every", o.csv_every, "A state row every N periods (default 10)")
      ->check(cli::integer_in(1, 1000000));
  app.add_option("--candump", o.candump_path, "Every frame sent and received (candump -l)");
  app.add_flag("--quiet", quiet, "No progress lines on stderr");
}

// The preflight options on app.
void add_preflight_options(CLI::App& app, icub::hil::PreflightCommandOptions& o,
                           bool& no_privileges, bool& no_host) {
  app.add_option("topology", o.topology_path,
                 "Topology file (YAML; default: the built-in icub_1khz.yaml)");
  app.add_option("--root", o.checks.root, "Read sysfs below this directory")->capture_default_str();
  app.add_option("--min-txqueuelen", o.checks.min_txqueuelen, "Warn below this txqueuelen")
      ->capture_default_str()
      ->check(cli::integer_in(1, 1000000));
  app.add_option("--cpu", o.checks.controller_cpu,
                 "The controller's core: check its isolation, governor and SMT sibling")
      ->check(cli::integer_in(0, 4095));
  app.add_flag("--allow-root", o.privilege_options.allow_root, "Accept running as root");
  app.add_flag("--no-privileges", no_privileges,
               "Skip this process's user and capability checks (when run by hand)");
  app.add_flag("--no-host", no_host, "Skip the kernel and core checks");
}

// The bus-load options on app.
void add_bus_load_options(CLI::App& app, icub::hil::BusLoadOptions& o) {
  app.add_option("topology", o.topology_path,
                 "Topology file (YAML, firmware_if/topology.hpp; default: the built-in "
                 "firmware_if/topologies/icub_1khz.yaml)");
  app.add_option("--limit", o.limit,
                 "Load limit for every bus, a fraction (default: each bus's load_limit, 0.8)")
      ->check(cli::number_in(0.01, 1.0));
  app.add_flag("--detail", o.detail, "Every stream of every bus");
  app.add_option("--json", o.json_path, "Write the report as JSON to this file");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"icub-controller: the iCub push-recovery controller on the robot's CAN buses"};
  app.set_version_flag("--version", icub::hil::program_version("icub-controller"),
                       "Print the version and exit");
  app.require_subcommand(0, 1);

  icub::hil::RobotOptions robot_options;
  bool robot_quiet = false;
  auto* robot = app.add_subcommand(
      "run",
      "Run the controller on the robot's CAN buses: privileges, pre-flight checks, the boards' "
      "start-up, real time; SIGINT/SIGTERM -> safe stop (docs/DEPLOYMENT.md)");
  add_run_options(*robot, robot_options, robot_quiet);

  icub::hil::PreflightCommandOptions pf;
  bool pf_no_privileges = false, pf_no_host = false;
  auto* preflight = app.add_subcommand(
      "preflight",
      "Pre-flight checks before `run`: CAN interfaces (up, CAN, bitrate, txqueuelen), the "
      "real-time kernel and core, this process's privileges; exit 1 on an error");
  add_preflight_options(*preflight, pf, pf_no_privileges, pf_no_host);

  icub::hil::InterfacesCommandOptions interfaces_options;
  auto* interfaces = app.add_subcommand(
      "interfaces", "Print `<interface> <bitrate>` per bus of a topology (toolchain/can-up.sh)");
  interfaces->add_option("topology", interfaces_options.topology_path,
                         "Topology file (YAML; default: the built-in icub_1khz.yaml)");

  icub::hil::BusLoadOptions bus_options;
  auto* bus = app.add_subcommand(
      "bus-load", "Worst-case load of every CAN bus of a topology; exit 1 above the limit");
  add_bus_load_options(*bus, bus_options);

  icub::hil::PrintConfigOptions print_config_options;
  auto* print_config = app.add_subcommand(
      "print-config",
      "Write the effective robot configuration (controller, startup, runner) as YAML; "
      "reading it back gives the same configuration");
  print_config->add_option("--config", print_config_options.config_path,
                           "The robot configuration file (default: the defaults)");

  cli::check_files_of_every_subcommand(app);
  CLI11_PARSE(app, argc, argv);

  if (robot->parsed()) {
    robot_options.progress = !robot_quiet;
    return icub::hil::robot_command(robot_options, std::cout, std::cerr);
  }
  if (preflight->parsed()) {
    pf.privileges = !pf_no_privileges;
    pf.host = !pf_no_host;
    return icub::hil::run_preflight(pf, std::cout, std::cerr);
  }
  if (interfaces->parsed()) {
    return icub::hil::run_interfaces(interfaces_options, std::cout, std::cerr);
  }
  if (print_config->parsed()) {
    return icub::hil::print_config_command(print_config_options, std::cout, std::cerr);
  }
  if (bus->parsed()) return icub::hil::bus_load_command(bus_options, std::cout, std::cerr);
  std::cout << app.help();
  return 0;
}
