#include "hil/apps/preflight_command.hpp"

#include <algorithm>
#include <iomanip>
#include <ostream>
#include <stdexcept>

#include "firmware_if/topology.hpp"

namespace icub::hil {
namespace {

[[nodiscard]] bool load(const std::string& path, const char* command, firmware_if::Topology& t,
                        std::ostream& err) {
  try {
    t = path.empty() ? firmware_if::default_topology() : firmware_if::load_topology(path);
    return true;
  } catch (const std::exception& e) {
    err << "icub-controller " << command << ": error: " << e.what() << "\n";
    return false;
  }
}

}  // namespace

void print_findings(const PreflightReport& report, std::ostream& out) {
  std::size_t bus_w = 3, if_w = 9, check_w = 5;
  for (const Finding& f : report.findings) {
    bus_w = std::max(bus_w, f.bus.size());
    if_w = std::max(if_w, f.interface.size());
    check_w = std::max(check_w, f.check.size());
  }
  const auto row = [&](const std::string& bus, const std::string& iface, const std::string& check,
                       const std::string& result, const std::string& message) {
    out << std::left << std::setw(static_cast<int>(bus_w + 2)) << bus
        << std::setw(static_cast<int>(if_w + 2)) << iface
        << std::setw(static_cast<int>(check_w + 2)) << check;
    if (message.empty()) {
      out << result << "\n";
    } else {
      out << std::setw(9) << result << message << "\n";
    }
  };
  row("bus", "interface", "check", "result", "");
  for (const Finding& f : report.findings) {
    row(f.bus.empty() ? "-" : f.bus, f.interface.empty() ? "-" : f.interface, f.check,
        severity_name(f.severity), f.message);
  }
  out << std::right;
}

int run_preflight(const PreflightCommandOptions& o, std::ostream& out, std::ostream& err) {
  firmware_if::Topology topology;
  if (!load(o.topology_path, "preflight", topology, err)) return 2;
  PreflightReport report;
  if (o.privileges) {
    const ProcessCredentials who = o.credentials ? o.credentials() : current_credentials();
    report.append(check_privileges(o.privilege_options, who));
  }
  if (o.host) report.append(check_host(o.checks));
  report.append(check_interfaces(topology, o.checks));

  out << "pre-flight: " << topology.source << " (" << topology.buses.size() << " buses), root "
      << o.checks.root << "\n";
  print_findings(report, out);
  const int errors = report.count(Severity::kError);
  const int warnings = report.count(Severity::kWarning);
  out << "boards and firmware versions: checked on the bus by the robot start-up "
         "(firmware_if::RobotInterface::startup_step)\n";
  out << "pre-flight: " << errors << " error(s), " << warnings
      << " warning(s): " << (errors ? "NOT READY" : "ready") << "\n";
  return errors ? 1 : 0;
}

int run_interfaces(const InterfacesCommandOptions& o, std::ostream& out, std::ostream& err) {
  firmware_if::Topology topology;
  if (!load(o.topology_path, "interfaces", topology, err)) return 2;
  for (const firmware_if::BusConfig& b : topology.buses) {
    if (b.transport != firmware_if::BusTransport::kSocketCan) continue;  // nothing to bring up
    out << b.interface << " " << static_cast<long long>(b.bitrate_bps) << "\n";
  }
  return 0;
}

}  // namespace icub::hil
