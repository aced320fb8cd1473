#include "hil/apps/robot_command.hpp"

#include <cmath>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/controller_config.hpp"
#include "firmware_if/shared_bus.hpp"
#include "firmware_if/socketcan.hpp"
#include "firmware_if/topology.hpp"
#include "hil/apps/preflight_command.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/runtime/realtime_runner.hpp"
#include "hil/runtime/supervisor_link.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

constexpr const char* kName = "icub-controller run";

// A stretched wall clock only where no real board waits on the bus's timing.
[[nodiscard]] bool transports_allow_time_scale(const firmware_if::Topology& topology, double scale,
                                               std::ostream& err) {
  if (!(scale >= 1.0 && scale <= 1000.0)) {
    err << kName << ": error: runner.time_scale (--time-scale): expected 1 to 1000, got " << scale
        << '\n';
    return false;
  }
  if (scale == 1.0) return true;
  for (const firmware_if::BusConfig& b : topology.buses) {
    const bool virtual_bus = b.transport == firmware_if::BusTransport::kSharedMemory ||
                             b.interface.rfind("vcan", 0) == 0;
    if (!virtual_bus) {
      err << kName << ": error: runner.time_scale " << scale << ": bus " << b.name << " is on "
          << b.interface << " (" << topology.source
          << "); a stretched clock is refused unless every bus is vcan or shared memory\n";
      return false;
    }
  }
  return true;
}

// One transport per bus, as the topology says.
struct HostBuses {
  std::vector<std::unique_ptr<firmware_if::SocketCan>> sockets;
  std::vector<std::unique_ptr<firmware_if::SharedBusPort>> shared;
  std::vector<firmware_if::CanTransport*> raw;
  std::vector<std::string> interfaces;  // the candump log's names, in bus order

  // time_scale: the runner's (the sockets' receive times in the controller's seconds).
  HostBuses(const firmware_if::Topology& topology, double time_scale) {
    for (const firmware_if::BusConfig& b : topology.buses) {
      // The candump log names a bus by its interface; a shared segment's name may be too long
      // for that format, so those buses go by their own name.
      interfaces.push_back(b.transport == firmware_if::BusTransport::kSharedMemory ? b.name
                                                                                   : b.interface);
      if (b.transport == firmware_if::BusTransport::kSharedMemory) {
        shared.push_back(std::make_unique<firmware_if::SharedBusPort>("/" + b.interface, "host"));
        raw.push_back(shared.back().get());
      } else {
        firmware_if::SocketCanConfig sc;
        sc.interface = b.interface;
        sc.time_scale = time_scale;
        sockets.push_back(std::make_unique<firmware_if::SocketCan>(sc));
        raw.push_back(sockets.back().get());
      }
    }
  }
};

void print_bus_counters(const firmware_if::RobotInterface& host, std::ostream& out) {
  out << "buses (frames from unknown sources, rejected by the decoder, send failures; frames "
         "that waited beyond the backlog bound, boards latched silent):\n";
  for (std::size_t b = 0; b < host.topology().buses.size(); ++b) {
    const firmware_if::BusCounters& c = host.counters(static_cast<int>(b));
    const firmware_if::BusConfig& bus = host.topology().buses[b];
    out << "  " << bus.name << " (" << bus.interface << "): " << c.unknown_source << " unknown, "
        << c.decode.rejected() << " rejected, " << c.send_failures << " send failures, "
        << c.setpoint_frames << " setpoint frames, " << c.backlog_frames << " backlog, "
        << c.silences << " silent\n";
  }
}

}  // namespace

RobotConfig robot_config_of(const RobotOptions& o) {
  RobotConfig c = o.config_path.empty() ? default_robot_config() : load_robot_config(o.config_path);
  if (o.priority) c.runner.realtime.priority = *o.priority;
  if (o.cpu) c.runner.realtime.cpu = *o.cpu;
  if (o.require_realtime) c.runner.realtime.required = true;
  if (o.lenient) c.runner.overrun.policy = OverrunPolicy::kLenient;
  if (o.max_consecutive_overruns)
    c.runner.overrun.max_consecutive_overruns = *o.max_consecutive_overruns;
  if (o.hard_deadline_ms) {
    c.runner.overrun.hard_deadline_ns =
        static_cast<std::int64_t>(std::llround(*o.hard_deadline_ms * 1e6));
    // The file's deadline is checked against the period when it is read; an override here.
    if (!(static_cast<double>(c.runner.overrun.hard_deadline_ns) < c.controller.period_s * 1e9)) {
      throw std::runtime_error("--deadline-ms: expected a deadline below the control period (" +
                               config::Range::format(c.controller.period_s * 1e3) +
                               " ms; 0: none), got " + config::Range::format(*o.hard_deadline_ms));
    }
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
  if (o.time_scale) c.runner.time_scale = *o.time_scale;
  return c;
}

namespace {

// The robot configuration (the file and the options) and the topology, checked against each
// other; false, with the error on err, when a file is bad or they disagree.
[[nodiscard]] bool load_configuration(const RobotOptions& o, RobotConfig& config,
                                      firmware_if::Topology& topology, std::ostream& out,
                                      std::ostream& err) {
  try {
    config = robot_config_of(o);
  } catch (const std::exception& e) {
    err << kName << ": error: " << e.what() << '\n';
    return false;
  }
  try {
    topology = o.topology_path.empty() ? firmware_if::default_topology()
                                       : firmware_if::load_topology(o.topology_path);
  } catch (const std::exception& e) {
    err << kName << ": error: " << e.what() << '\n';
    return false;
  }
  out << kName << ": topology " << topology.source << " (" << topology.buses.size() << " buses)\n";
  const control::ControllerConfig& cc = config.controller;
  const double topology_hz = topology.control_rate_hz;
  if (std::abs(cc.period_s * topology_hz - 1.0) > 1e-9) {
    err << kName << ": error: "
        << (o.config_path.empty() ? std::string("the default configuration") : o.config_path)
        << ": controller.period_s: " << cc.period_s << " s (" << 1.0 / cc.period_s
        << " Hz), but the topology " << topology.source << " runs at " << topology_hz << " Hz\n";
    return false;
  }
  if (!o.config_path.empty()) out << kName << ": configuration from " << o.config_path << '\n';
  return transports_allow_time_scale(topology, config.runner.time_scale, err);
}

}  // namespace

int robot_command(const RobotOptions& o, std::ostream& out, std::ostream& err) {
  RobotConfig config;
  firmware_if::Topology topology;
  if (!load_configuration(o, config, topology, out, err)) return 2;
  const control::ControllerConfig& cc = config.controller;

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
    std::unique_ptr<SupervisorSegment> supervisor;
    // Done, however the run ends (an error too): the supervisor stops waiting for the controller.
    struct DoneOnExit {
      const std::unique_ptr<SupervisorSegment>& segment;
      ~DoneOnExit() {
        if (segment != nullptr) segment->set_controller_done();
      }
    } done_on_exit{supervisor};
    std::unique_ptr<SupervisorHook> hook;
    RunnerConfig rc = config.runner;
    rc.period_ns = static_cast<std::int64_t>(std::llround(cc.period_s * 1e9));
    rc.progress = o.progress ? &err : nullptr;
    if (!o.supervisor.empty()) {
      // Follow the supervisor's grid, offset by the sync offset (stretched with the clock).
      supervisor = std::make_unique<SupervisorSegment>(o.supervisor, false, o.supervisor_wait_s);
      if (supervisor->controller_done()) {  // a crashed supervisor's segment, its run over
        err << kName << ": error: " << supervisor->name()
            << ": the segment belongs to a run that has ended (a supervisor left it behind); "
               "start the supervisor again\n";
        supervisor.reset();  // not this run's to mark done
        return 1;
      }
      std::int64_t start_ns = 0, period_ns = 0;
      double t0_s = 0.0;
      if (!supervisor->wait_grid(o.supervisor_wait_s, start_ns, t0_s, period_ns)) {
        err << kName << ": error: " << supervisor->name() << ": the supervisor published no "
            << "time grid in " << o.supervisor_wait_s << " s\n";
        return 1;
      }
      const std::int64_t wall_period_ns =
          std::llround(static_cast<double>(rc.period_ns) * rc.time_scale);
      if (period_ns != wall_period_ns) {
        err << kName << ": error: " << supervisor->name() << ": the supervisor's period is "
            << period_ns << " ns, the controller's " << wall_period_ns << " ns (rate "
            << topology.control_rate_hz << " Hz, time scale " << rc.time_scale << ")\n";
        return 2;
      }
      rc.start_ns = start_ns + std::llround(o.sync_offset_ms * 1e6 * rc.time_scale);
      hook = std::make_unique<SupervisorHook>(*supervisor);
      rc.hook = hook.get();
    }
    // The buses after the supervisor's grid: a SIL plant owns the shared ones.
    HostBuses host(topology, rc.time_scale);
    RealtimeRunner runner(rc, host.interfaces);
    std::vector<firmware_if::CanTransport*> buses;
    for (std::size_t b = 0; b < host.raw.size(); ++b) {
      buses.push_back(runner.wrap(*host.raw[b], static_cast<int>(b)));
    }
    ControllerNode node(topology, buses, model::icub_model(), cc, config.startup);
    if (supervisor != nullptr && monotonic_now_ns() > rc.start_ns) {
      err << kName
          << ": warning: configured after the supervisor's start; the first periods are "
             "late\n";
    }
    const RunnerReport r = runner.run(node);
    print_realtime_report(out, r.realtime);
    print_runner_report(out, r);
    print_bus_counters(node.interface(), out);
    bool corrupt = false;  // a shared bus's segment held what no side writes: reported bus_off
    for (const auto& p : host.shared) {
      if (!p->corrupt()) continue;
      err << kName << ": error: the bus is corrupt: " << p->corruption() << '\n';
      corrupt = true;
    }
    if (corrupt || r.final_state == NodeState::kFailed) return 1;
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
