// `icub-controller bus-load [TOPOLOGY.yaml] [--limit F] [--detail] [--json FILE]`: the worst-case
// load of every CAN bus of a topology (firmware_if/bus_load.hpp): periodic traffic at the
// configured rates, STATUS on change at its budgeted maximum, the polling budget, every frame at
// its worst-case stuffed length. Prints a table per bus (with --detail, every stream), the traffic
// sent every control period against the period, and the fault-detection bounds the rates imply.
// Exit status: 0 all buses within their limit, 1 a bus above it, 2 a bad topology file or
// option (the message names the file and field).
#pragma once

#include <iosfwd>
#include <string>

namespace icub::hil {

struct BusLoadOptions {
  std::string topology_path;  // empty: the built-in default topology
  double limit = -1.0;        // > 0: overrides every bus's load_limit
  bool detail = false;
  std::string json_path;  // empty: none
};

[[nodiscard]] int bus_load_command(const BusLoadOptions& options, std::ostream& out,
                                   std::ostream& err);

}  // namespace icub::hil
