#include "hil/apps/robot_command.hpp"

#include <cmath>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/controller_config.hpp"
#include "firmware_if/socketcan.hpp"
#include "firmware_if/topology.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/apps/preflight_command.hpp"
#include "hil/runtime/realtime_runner.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

constexpr const char* kName = "icub-sil robot";

void print_bus_counters(const firmware_if::RobotInterface& host, std::ostream& out) {
  out << "buses (frames from unknown sources, rejected by the decoder, send failures):\n";
  for (std::size_t b = 0; b < host.topology().buses.size(); ++b) {
    const firmware_if::BusCounters& c = host.counters(static_cast<int>(b));
    const firmware_if::BusConfig& bus = host.topology().buses[b];
    out << "  " << bus.name << " (" << bus.interface << "): " << c.unknown_source << " unknown, "
        << c.decode.rejected() << " rejected, " << c.send_failures << " send failures, "
        << c.setpoint_frames << " setpoint frames\n";
  }
}

}  // namespace

RobotConfig robot_config_of(const RobotOptions& o) {
  RobotConfig c =
      o.config_path.empty() ? default_robot_config() : load_robot_config(o.config_path);
  if (o.priority) c.runner.realtime.priority = *o.priority;
  if (o.cpu) c.runner.realtime.cpu = *o.cpu;
  if (o.require_realtime) c.runner.realtime.required = true;
  if (o.lenient) c.runner.overrun.policy = OverrunPolicy::kLenient;
  if (o.max_consecutive_overruns) c.runner.overrun.max_consecutive_overruns = *o.max_consecutive_overruns;
  if (o.hard_deadline_ms) {
    c.runner.overrun.hard_deadline_ns = static_cast<std::int64_t>(std::llround(*o.hard_deadline_ms * 1e6));
  }
  if (o.duration_s) c.runner.duration_s = *o.duration_s;
  if (o.supported) c.runner.supported = true;
  if (o.startup) {
    if (*o.startup != "crane" && *o.startup != "standing") {
      throw std::runtime_error("--startup: expected crane or standing, got '" + *o.startup + "'");
    }
    c.startup.crane.enabled = *o.startup == "crane";
  }
  if (o.gain_ramp_s) c.controller.gain_ramp_s = *o.gain_ramp_s;
  if (o.csv_path) c.runner.csv_path = *o.csv_path;
  if (o.csv_every) c.runner.csv_every = *o.csv_every;
  if (o.candump_path) c.runner.candump_path = *o.candump_path;
  return c;
}

int robot_command(const RobotOptions& o, std::ostream& out, std::ostream& err) {
  RobotConfig config;
  try {
    config = robot_config_of(o);
  } catch (const std::exception& e) {
    err << kName << ": error: " << e.what() << '\n';
    return 2;
  }
  firmware_if::Topology topology;
  try {
    topology = o.topology_path.empty() ? firmware_if::default_topology()
                                       : firmware_if::load_topology(o.topology_path);
  } catch (const std::exception& e) {
    err << kName << ": error: " << e.what() << '\n';
    return 2;
  }
  out << kName << ": topology " << topology.source << " (" << topology.buses.size() << " buses)\n";
  control::ControllerConfig& cc = config.controller;
  const double topology_hz = topology.control_rate_hz;
  if (std::abs(cc.period_s * topology_hz - 1.0) > 1e-9) {
    err << kName << ": error: "
        << (o.config_path.empty() ? std::string("the default configuration") : o.config_path)
        << ": controller.period_s: " << cc.period_s << " s (" << 1.0 / cc.period_s
        << " Hz), but the topology " << topology.source << " runs at " << topology_hz << " Hz\n";
    return 2;
  }
  if (!o.config_path.empty()) out << kName << ": configuration from " << o.config_path << '\n';

  // Least privilege first: nothing is opened as root unless asked for.
  PrivilegeOptions po;
  po.allow_root = o.allow_root;
  po.rt_priority = config.runner.realtime.priority;
  PreflightReport checks =
      check_privileges(po, o.credentials ? o.credentials() : current_credentials());
  if (!o.skip_preflight) checks.append(check_interfaces(topology, o.preflight));
  print_findings(checks, out);
  if (!checks.ok()) {
    err << kName << ": error: " << checks.count(Severity::kError)
        << " pre-flight error(s) (the table above says what to do); nothing was sent\n";
    return 1;
  }

  try {
    std::vector<std::unique_ptr<firmware_if::SocketCan>> sockets;
    std::vector<std::string> interfaces;
    for (const firmware_if::BusConfig& b : topology.buses) {
      firmware_if::SocketCanConfig sc;
      sc.interface = b.interface;
      sockets.push_back(std::make_unique<firmware_if::SocketCan>(sc));
      interfaces.push_back(b.interface);
    }
    RunnerConfig rc = config.runner;
    rc.period_ns = static_cast<std::int64_t>(std::llround(cc.period_s * 1e9));
    rc.progress = o.progress ? &err : nullptr;
    RealtimeRunner runner(rc, interfaces);
    std::vector<firmware_if::CanTransport*> buses;
    for (std::size_t b = 0; b < sockets.size(); ++b) {
      buses.push_back(runner.wrap(*sockets[b], static_cast<int>(b)));
    }
    ControllerNode node(topology, buses, model::icub_model(), cc, config.startup);
    const RunnerReport r = runner.run(node);
    print_realtime_report(out, r.realtime);
    print_runner_report(out, r);
    print_bus_counters(node.interface(), out);
    if (r.final_state == NodeState::kFailed) return 1;
    if (r.stop_cause == StopCause::kStartupFault) {
      err << kName << ": the crane start-up stopped: " << node.error() << '\n';
      return 1;
    }
    if (r.final_state == NodeState::kStopping) {
      out << kName
          << ": the boards hold position (not idled: pass --supported once the robot "
             "is on the crane)\n";
    }
    return 0;
  } catch (const std::exception& e) {
    err << kName << ": error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace icub::hil
