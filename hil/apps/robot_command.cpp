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
#include "hil/experiments/push_experiment.hpp"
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

int robot_command(const RobotOptions& o, std::ostream& out, std::ostream& err) {
  if (o.startup != "crane" && o.startup != "standing") {
    err << kName << ": error: --startup: expected crane or standing, got '" << o.startup << "'\n";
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
  control::ControllerConfig cc;
  if (!o.controller_path.empty()) {
    try {
      const PushExperiment e = load_push_experiment(o.controller_path);
      const double topology_hz = topology.control_rate_hz;
      if (e.rate_hz != static_cast<int>(std::lround(topology_hz))) {
        err << kName << ": error: " << o.controller_path << ": experiment.rate_hz: " << e.rate_hz
            << " Hz, but the topology " << topology.source << " runs at " << topology_hz << " Hz\n";
        return 2;
      }
      cc = experiment_controller_config(e);
    } catch (const std::exception& e) {
      err << kName << ": error: " << e.what() << '\n';
      return 2;
    }
    out << kName << ": controller from " << o.controller_path << '\n';
  }

  // Least privilege first: nothing is opened as root unless asked for.
  PrivilegeOptions po;
  po.allow_root = o.allow_root;
  po.rt_priority = o.priority;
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
    RunnerConfig rc;
    rc.realtime.priority = o.priority;
    rc.realtime.cpu = o.cpu;
    rc.realtime.required = o.require_realtime;
    rc.overrun.policy = o.lenient ? OverrunPolicy::kLenient : OverrunPolicy::kStrict;
    rc.overrun.max_consecutive_overruns = o.max_consecutive_overruns;
    rc.overrun.hard_deadline_ns = static_cast<std::int64_t>(o.hard_deadline_ms * 1e6);
    rc.duration_s = o.duration_s;
    rc.supported = o.supported;
    rc.csv_path = o.csv_path;
    rc.csv_every = o.csv_every;
    rc.candump_path = o.candump_path;
    rc.progress = o.progress ? &err : nullptr;
    RealtimeRunner runner(rc, interfaces);
    std::vector<firmware_if::CanTransport*> buses;
    for (std::size_t b = 0; b < sockets.size(); ++b) {
      buses.push_back(runner.wrap(*sockets[b], static_cast<int>(b)));
    }
    ControllerNodeConfig nc;
    nc.crane.enabled = o.startup == "crane";
    if (nc.crane.enabled && !(cc.gain_ramp_s > 0.0)) cc.gain_ramp_s = o.gain_ramp_s;
    ControllerNode node(topology, buses, model::icub_model(), cc, nc);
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
