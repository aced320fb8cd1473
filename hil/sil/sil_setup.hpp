// What the SIL processes (hil/sil/sil_modes.hpp) share: the experiment and topology they run, the
// names of the shared segments, the host's identifiers. Configure time only.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware_if/can_frame.hpp"
#include "firmware_if/topology.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/sil/sil_modes.hpp"

namespace icub::hil::sil_detail {

inline PushExperiment experiment(const SilOptions& o) {
  PushExperiment e =
      o.experiment_path.empty() ? PushExperiment{} : load_push_experiment(o.experiment_path);
  if (e.rate_hz != 1000) {
    throw std::runtime_error(
        (o.experiment_path.empty() ? std::string("the experiment") : o.experiment_path) +
        ": experiment.rate_hz: found " + std::to_string(e.rate_hz) +
        ", expected 1000 (the topology's rates are for a 1 kHz controller over CAN)");
  }
  // The plant applies one push, after one-foot balance (hil/sil/plant_process.cpp).
  if (e.two_feet) {
    throw std::runtime_error(o.experiment_path +
                             ": experiment.stance: found two_feet, expected left or right for "
                             "the SIL processes (one push after one-foot balance; pushes on two "
                             "feet run in icub-sil push-recovery)");
  }
  if (e.push_list && (e.pushes.size() != 1 || e.pushes[0].timing != PushTiming::kAfterOneFoot)) {
    throw std::runtime_error(o.experiment_path +
                             ": experiment.pushes: found a pushes list, expected one push after "
                             "one-foot balance for the SIL processes (several pushes run in "
                             "icub-sil push-recovery)");
  }
  if (o.max_duration_s > 0.0) e.max_duration_s = o.max_duration_s;
  return e;
}

inline firmware_if::Topology topology(const SilOptions& o) {
  firmware_if::Topology t = o.topology_path.empty() ? firmware_if::default_topology()
                                                    : firmware_if::load_topology(o.topology_path);
  if (std::llround(t.control_rate_hz) != 1000) {
    throw std::runtime_error(t.source + ": control_rate_hz: found " +
                             std::to_string(t.control_rate_hz) + ", expected 1000 for SIL");
  }
  if (t.buses.size() > 16) {
    throw std::runtime_error(t.source + ": buses: " + std::to_string(t.buses.size()) +
                             " buses, the SIL link carries at most 16");
  }
  if (o.mode != SilMode::kPaced && !o.keep_interfaces) {
    for (std::size_t b = 0; b < t.buses.size(); ++b)
      t.buses[b].interface = "vcan" + std::to_string(b);
  }
  return t;
}

// The shared virtual bus of a topology's bus: "/<session>-<bus>" (the host opens "/" + the
// interface name of the topology written for it).
inline std::string bus_segment_name(const SilOptions& o, const firmware_if::BusConfig& b) {
  return o.session + "-" + b.name;
}
inline std::string bus_segment(const SilOptions& o, const firmware_if::BusConfig& b) {
  std::string name = "/";  // appended, not "/" + ...: GCC 12's -Wrestrict misfires on that
  name += bus_segment_name(o, b);
  return name;
}

// The controller's supervisor link, owned by the plant: "/<session>-supervisor".
inline std::string supervisor_segment(const SilOptions& o) {
  if (o.session.empty() || o.session.find('/') != std::string::npos) {
    throw std::runtime_error("--session '" + o.session +
                             "': a session name is one word without '/' (it names the shared "
                             "memory segments /<session>-...)");
  }
  return o.session + "-supervisor";
}

// Every standard identifier whose source address is the host's (bits 7..4 = 0): what a board's
// socket accepts on vcan (the host's polling, setpoints and broadcasts, not the other boards').
inline std::vector<std::uint16_t> host_ids() {
  std::vector<std::uint16_t> ids;
  for (unsigned c = 0; c < 8; ++c) {
    for (unsigned low = 0; low < 16; ++low) {
      ids.push_back(static_cast<std::uint16_t>((c << 8) | low));
    }
  }
  return ids;
}

inline const char* mode_name(SilMode m) {
  switch (m) {
    case SilMode::kPaced:
      return "paced";
    case SilMode::kVcan:
      return "vcan";
    case SilMode::kLockstep:
      return "lockstep";
  }
  return "?";
}

}  // namespace icub::hil::sil_detail
