// icub-controller: the controller on the robot's control PC. It links no simulator and no fault
// injection (tests/hil/apps/controller_program_test checks its symbols); the software-in-the-loop
// modes run this same program against a simulated plant.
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
  robot->add_option("--topology", robot_options.topology_path,
                    "Topology file (YAML; default: the built-in icub_1khz.yaml)");
  robot->add_flag("--allow-root", robot_options.allow_root,
                  "Run as root (refused otherwise: run as the user icub with CAP_SYS_NICE and "
                  "CAP_IPC_LOCK)");
  robot->add_flag("--skip-preflight", robot_options.skip_preflight,
                  "Skip the interface checks (the privileges are always checked)");
  // The file's settings (--config) with these options' overrides: an option given replaces the
  // file's field (hil/apps/robot_command.hpp).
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
  robot->add_option("--supervisor", robot_options.supervisor,
                    "Follow a supervisor on this host: the name of its shared-memory segment "
                    "(its time grid, requests and the controller's status; "
                    "hil/runtime/supervisor_link.hpp)");
  robot
      ->add_option("--sync-offset-ms", robot_options.sync_offset_ms,
                   "With --supervisor: the controller's period starts this long into the "
                   "supervisor's")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  robot
      ->add_option("--time-scale", robot_options.time_scale,
                   "Wall-clock time per controller time, >= 1 (an emulated host slower than "
                   "real time; runner.time_scale, default 1); refused unless every bus is vcan "
                   "or shared memory")
      ->check(CLI::Range(1.0, 1000.0));
  robot
      ->add_option("--startup", robot_options.startup,
                   "crane: the robot on the crane, feet free: homing in position mode, F/T "
                   "offset calibration, then lower it onto its feet; torque mode from gravity "
                   "compensation and the gain ramp (docs/DEPLOYMENT.md); standing: the boards "
                   "straight to torque mode (default: crane)")
      ->check(CLI::IsMember({"crane", "standing"}));
  robot
      ->add_option("--gain-ramp", robot_options.gain_ramp_s,
                   "The controller's gains ramp from 0 over this long, s "
                   "(controller.gain_ramp_s; default 2)")
      ->check(CLI::Range(0.0, 30.0));
  robot->add_option("--csv", robot_options.csv_path, "State log (CSV, from the logger thread)");
  robot->add_option("--csv-every", robot_options.csv_every,
                    "A state row every N periods (default 10)")
      ->check(CLI::Range(1, 1000000));
  robot->add_option("--candump", robot_options.candump_path,
                    "Every frame sent and received (candump -l)");
  robot->add_flag("--quiet", robot_quiet, "No progress lines on stderr");

  icub::hil::PreflightCommandOptions pf;
  bool pf_no_privileges = false, pf_no_host = false;
  auto* preflight = app.add_subcommand(
      "preflight",
      "Pre-flight checks before `run`: CAN interfaces (up, CAN, bitrate, txqueuelen), the "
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

  icub::hil::PrintConfigOptions print_config_options;
  auto* print_config = app.add_subcommand(
      "print-config",
      "Write the effective robot configuration (controller, startup, runner) as YAML; "
      "reading it back gives the same configuration");
  print_config->add_option("--config", print_config_options.config_path,
                           "The robot configuration file (default: the defaults)");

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
