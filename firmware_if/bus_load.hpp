// Worst-case CAN bus load of a topology, and the fault-detection latencies its rates imply
// (docs/design.md, CAN; firmware_if/PROTOCOL.md section 7). Every frame is counted at its
// worst-case length with bit stuffing (worst_case_frame_bits). Configure-time; allocates.
#pragma once

#include <string>
#include <vector>

#include "firmware_if/topology.hpp"

namespace icub::firmware_if {

enum class TrafficClass { kPeriodic, kSporadic, kPolling };
const char* traffic_class_name(TrafficClass c) noexcept;

// One stream of frames on a bus.
struct TrafficLine {
  std::string what;  // "setpoints 0x10F", "l_hip_pitch feedback", ...
  TrafficClass traffic = TrafficClass::kPeriodic;
  double frames_per_s = 0.0;
  int data_bytes = 0;
  int bits_per_frame = 0;  // worst case
  double bits_per_s() const noexcept { return frames_per_s * bits_per_frame; }
};

struct BusLoad {
  std::string bus;
  double bitrate_bps = 0.0;
  double limit = 0.0;
  std::vector<TrafficLine> lines;
  double periodic_bps = 0.0;
  double sporadic_bps = 0.0;  // STATUS on change at its budgeted maximum rate
  double polling_bps = 0.0;   // the polling budget, request and reply
  double total_bps() const noexcept { return periodic_bps + sporadic_bps + polling_bps; }
  double load() const noexcept { return total_bps() / bitrate_bps; }
  bool over_limit() const noexcept { return load() > limit; }
  // The streams sent every control period (those at the control rate), in one period: what must
  // fit for the setpoint to reach the bus in the cycle of the feedback it used, s.
  double every_cycle_busy_s = 0.0;
};

std::vector<BusLoad> bus_loads(const Topology& topology);

// Worst-case time from a fault to the host seeing it, s (PROTOCOL.md section 7).
struct DetectionBound {
  std::string fault;  // "silent joint board", ...
  std::string where;  // the bus and board it is worst on
  double bound_s = 0.0;
  std::string derivation;  // the terms, for the table
};
std::vector<DetectionBound> detection_bounds(const Topology& topology);

}  // namespace icub::firmware_if
