#include "firmware_if/bus_load.hpp"

#include <algorithm>
#include <cstdio>

#include "firmware_if/can_frame.hpp"

namespace icub::firmware_if {
namespace {

void add(BusLoad& b, std::string what, TrafficClass c, double hz, int bytes) {
  if (hz <= 0.0) return;
  TrafficLine l;
  l.what = std::move(what);
  l.traffic = c;
  l.frames_per_s = hz;
  l.data_bytes = bytes;
  l.bits_per_frame = worst_case_frame_bits(bytes);
  b.lines.push_back(std::move(l));
}

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

const char* traffic_class_name(TrafficClass c) noexcept {
  switch (c) {
    case TrafficClass::kPeriodic:
      return "periodic";
    case TrafficClass::kSporadic:
      return "sporadic";
    case TrafficClass::kPolling:
      return "polling";
  }
  return "unknown";
}

std::vector<BusLoad> bus_loads(const Topology& t) {
  std::vector<BusLoad> out;
  for (const BusConfig& bus : t.buses) {
    BusLoad b;
    b.bus = bus.name;
    b.bitrate_bps = bus.bitrate_bps;
    b.limit = bus.load_limit;
    const bool torque_boards =
        std::any_of(bus.boards.begin(), bus.boards.end(),
                    [](const BoardConfig& x) { return x.kind == BoardKind::kJoint; });
    if (torque_boards) add(b, "setpoints 0x10F", TrafficClass::kPeriodic, t.control_rate_hz, 8);
    for (const BoardConfig& x : bus.boards) {
      switch (x.kind) {
        case BoardKind::kJoint:
          add(b, x.name + " feedback", TrafficClass::kPeriodic, x.joint.feedback_hz, 8);
          add(b, x.name + " STATUS", TrafficClass::kPeriodic, x.joint.status_hz, 8);
          add(b, x.name + " STATUS on change", TrafficClass::kSporadic,
              x.joint.status_sporadic_max_hz, 8);
          break;
        case BoardKind::kStrain:
          add(b, x.name + " force", TrafficClass::kPeriodic, x.strain.rate_hz, 7);
          add(b, x.name + " torque", TrafficClass::kPeriodic, x.strain.rate_hz, 7);
          break;
        case BoardKind::kInertial:
          add(b, x.name + " quaternion", TrafficClass::kPeriodic, x.inertial.quaternion_hz, 8);
          add(b, x.name + " gyro", TrafficClass::kPeriodic, x.inertial.gyro_hz, 6);
          add(b, x.name + " accelerometer", TrafficClass::kPeriodic, x.inertial.accelerometer_hz,
              6);
          break;
      }
    }
    // Polling at run time (mode checks, re-initialisation): request and reply, 8 bytes at worst.
    // The start-up's one-off commands (POSITION_MOVE: 7 bytes once per joint) are not periodic.
    add(b, "polling requests", TrafficClass::kPolling, bus.polling_hz, 8);
    add(b, "polling replies", TrafficClass::kPolling, bus.polling_hz, 8);
    for (const TrafficLine& l : b.lines) {
      switch (l.traffic) {
        case TrafficClass::kPeriodic:
          b.periodic_bps += l.bits_per_s();
          if (l.frames_per_s >= t.control_rate_hz)
            b.every_cycle_busy_s += l.bits_per_frame / b.bitrate_bps;
          break;
        case TrafficClass::kSporadic:
          b.sporadic_bps += l.bits_per_s();
          break;
        case TrafficClass::kPolling:
          b.polling_bps += l.bits_per_s();
          break;
      }
    }
    out.push_back(std::move(b));
  }
  return out;
}

std::vector<DetectionBound> detection_bounds(const Topology& t) {
  const double period = 1.0 / t.control_rate_hz;
  // A frame queued on a bus whose load is below 100% and whose per-cycle traffic fits the period
  // reaches the host within one period; the host reads once per period.
  DetectionBound silent{"silent joint board", "", 0.0, ""};
  DetectionBound fault{"fault word (STATUS)", "", 0.0, ""};
  DetectionBound stale{"stale F/T or IMU", "", 0.0, ""};
  DetectionBound watchdog{"lost setpoints (board watchdog)", "", 0.0, ""};
  for (const BusConfig& bus : t.buses) {
    for (const BoardConfig& x : bus.boards) {
      const std::string where =
          bus.name + " address " + std::to_string(x.address) + " (" + x.name + ")";
      if (x.kind == BoardKind::kJoint) {
        const double s = (t.silent_after_periods + 1) * period + 1.0 / x.joint.feedback_hz;
        if (s > silent.bound_s) {
          silent = {silent.fault, where, s,
                    fmt("(%.0f + 1) periods of %.4g s + one feedback interval %.4g s",
                        t.silent_after_periods, period, 1.0 / x.joint.feedback_hz)};
        }
        const bool sporadic = x.joint.status_sporadic_max_hz > 0.0;
        const double wait =
            sporadic ? 1.0 / x.joint.status_sporadic_max_hz : 1.0 / x.joint.status_hz;
        const double f = wait + 2.0 * period;
        if (f > fault.bound_s) {
          fault = {fault.fault, where, f,
                   sporadic
                       ? fmt("the sporadic STATUS rate limit %.4g s + queueing %.4g s + the host's "
                             "read %.4g s",
                             wait, period, period)
                       : fmt("the STATUS period %.4g s + queueing %.4g s + the host's read %.4g s",
                             wait, period, period)};
        }
        if (x.joint.watchdog_s > watchdog.bound_s) {
          watchdog = {watchdog.fault, where, x.joint.watchdog_s, "the board's setpoint watchdog"};
        }
      } else {
        const double r = x.kind == BoardKind::kStrain
                             ? x.strain.rate_hz
                             : std::min({x.inertial.quaternion_hz, x.inertial.gyro_hz,
                                         x.inertial.accelerometer_hz});
        const double s = (t.stale_after_periods + 1) * period + 1.0 / r;
        if (s > stale.bound_s) {
          stale = {stale.fault, where, s,
                   fmt("(%.0f + 1) periods of %.4g s + one frame interval %.4g s",
                       t.stale_after_periods, period, 1.0 / r)};
        }
      }
    }
  }
  return {silent, fault, stale, watchdog};
}

}  // namespace icub::firmware_if
