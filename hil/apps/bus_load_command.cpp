#include "hil/apps/bus_load_command.hpp"

#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <stdexcept>

#include "firmware_if/bus_load.hpp"
#include "firmware_if/topology.hpp"
#include "hil/runtime/json_report.hpp"

namespace icub::hil {
namespace {

std::string format(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* f, ...) {
  char buf[256];
  va_list args;
  va_start(args, f);
  std::vsnprintf(buf, sizeof buf, f, args);
  va_end(args);
  return buf;
}

void write_json(const std::string& path, const firmware_if::Topology& t,
                const std::vector<firmware_if::BusLoad>& loads,
                const std::vector<firmware_if::DetectionBound>& bounds) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write the JSON report");
  JsonReport buses = JsonReport::array();
  for (const firmware_if::BusLoad& b : loads) {
    JsonReport streams = JsonReport::array();
    for (const firmware_if::TrafficLine& l : b.lines) {
      streams.push_back({{"what", l.what},
                         {"class", firmware_if::traffic_class_name(l.traffic)},
                         {"frames_per_s", l.frames_per_s},
                         {"bits_per_frame", l.bits_per_frame}});
    }
    buses.push_back({{"name", b.bus},
                     {"bitrate_bps", b.bitrate_bps},
                     {"periodic_bps", b.periodic_bps},
                     {"sporadic_bps", b.sporadic_bps},
                     {"polling_bps", b.polling_bps},
                     {"load", b.load()},
                     {"limit", b.limit},
                     {"every_cycle_busy_s", b.every_cycle_busy_s},
                     {"over_limit", b.over_limit()},
                     {"streams", std::move(streams)}});
  }
  JsonReport detection = JsonReport::array();
  for (const firmware_if::DetectionBound& d : bounds) {
    detection.push_back({{"fault", d.fault}, {"bound_s", d.bound_s}, {"where", d.where}});
  }
  JsonReport report;
  report["topology"] = t.source;
  report["control_rate_hz"] = t.control_rate_hz;
  report["buses"] = std::move(buses);
  report["detection_bounds"] = std::move(detection);
  write_json_report(f, report);
}

}  // namespace

int bus_load_command(const BusLoadOptions& o, std::ostream& out, std::ostream& err) {
  firmware_if::Topology t;
  try {
    t = o.topology_path.empty() ? firmware_if::default_topology()
                                : firmware_if::load_topology(o.topology_path);
  } catch (const std::exception& e) {
    err << "icub-controller bus-load: error: " << e.what() << "\n";
    return 2;
  }
  if (o.limit > 0.0) {
    for (firmware_if::BusConfig& b : t.buses) b.load_limit = o.limit;
  }
  const std::vector<firmware_if::BusLoad> loads = firmware_if::bus_loads(t);
  const std::vector<firmware_if::DetectionBound> bounds = firmware_if::detection_bounds(t);
  const double period_s = 1.0 / t.control_rate_hz;

  out << "CAN bus load: " << t.source << "\n"
      << format(
             "  control rate %.0f Hz; worst-case frame lengths with bit stuffing "
             "(135 bits for 8 bytes)\n\n",
             t.control_rate_hz);
  out << format("  %-18s %6s %10s %10s %10s %10s %7s %6s %12s  %s\n", "bus", "boards", "periodic",
                "sporadic", "polling", "total", "load", "limit", "every cycle", "verdict");
  out << format("  %-18s %6s %10s %10s %10s %10s %7s %6s %12s\n", "", "", "kbit/s", "kbit/s",
                "kbit/s", "kbit/s", "%", "%", "us / period");
  int over = 0;
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const firmware_if::BusLoad& b = loads[i];
    const bool cycle_fits = b.every_cycle_busy_s <= period_s;
    over += b.over_limit() ? 1 : 0;
    out << format("  %-18s %6zu %10.1f %10.1f %10.1f %10.1f %7.1f %6.0f %5.0f / %4.0f  %s\n",
                  b.bus.c_str(), t.buses[i].boards.size(), b.periodic_bps / 1e3,
                  b.sporadic_bps / 1e3, b.polling_bps / 1e3, b.total_bps() / 1e3, 100.0 * b.load(),
                  100.0 * b.limit, 1e6 * b.every_cycle_busy_s, 1e6 * period_s,
                  b.over_limit() ? "OVER THE LIMIT" : (cycle_fits ? "ok" : "ok (cycle overflows)"));
  }
  if (o.detail) {
    for (const firmware_if::BusLoad& b : loads) {
      out << "\n  " << b.bus << format(" (%.0f kbit/s):\n", b.bitrate_bps / 1e3);
      out << format("    %-34s %-9s %9s %6s %6s %9s\n", "stream", "class", "frames/s", "bytes",
                    "bits", "kbit/s");
      for (const firmware_if::TrafficLine& l : b.lines) {
        out << format("    %-34s %-9s %9.1f %6d %6d %9.2f\n", l.what.c_str(),
                      firmware_if::traffic_class_name(l.traffic), l.frames_per_s, l.data_bytes,
                      l.bits_per_frame, l.bits_per_s() / 1e3);
      }
    }
  }
  out << "\n  fault-detection bounds from these rates (firmware_if/PROTOCOL.md section 7):\n";
  for (const firmware_if::DetectionBound& d : bounds) {
    if (d.where.empty()) continue;  // no board of that kind
    out << format("    %-32s %6.1f ms  %s; worst: %s\n", d.fault.c_str(), 1e3 * d.bound_s,
                  d.derivation.c_str(), d.where.c_str());
  }
  if (!o.json_path.empty()) {
    try {
      write_json(o.json_path, t, loads, bounds);
    } catch (const std::exception& e) {
      err << "icub-controller bus-load: error: " << e.what() << "\n";
      return 2;
    }
    out << "\n  JSON: " << o.json_path << "\n";
  }
  if (over > 0) {
    out << "\n  " << over << " bus(es) above the load limit: refused\n";
    return 1;
  }
  out << "\n  every bus within its limit\n";
  return 0;
}

}  // namespace icub::hil
