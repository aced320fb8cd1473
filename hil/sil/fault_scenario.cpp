#include "hil/sil/fault_scenario.hpp"

#include <cmath>
#include <filesystem>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "firmware_if/yaml_reader.hpp"

namespace icub::hil {
namespace {

using yaml::optional;
using yaml::Reader;

constexpr std::array<const char*, kNumFaultKinds> kKindNames = {"frame_loss",
                                                                "loss_burst",
                                                                "late_frames",
                                                                "duplicated_frames",
                                                                "corrupt_payload",
                                                                "wrong_dlc",
                                                                "silent_joint_board",
                                                                "board_reset",
                                                                "overcurrent",
                                                                "encoder_jump",
                                                                "encoder_out_of_range",
                                                                "ft_spike",
                                                                "ft_loss",
                                                                "imu_loss",
                                                                "bus_off",
                                                                "babbling_node",
                                                                "controller_overrun"};

bool is_frame_fault(FaultKind k) noexcept {
  return k == FaultKind::kFrameLoss || k == FaultKind::kLossBurst || k == FaultKind::kLateFrames ||
         k == FaultKind::kDuplicatedFrames || k == FaultKind::kCorruptPayload ||
         k == FaultKind::kWrongDlc;
}
bool is_joint_fault(FaultKind k) noexcept {
  return k == FaultKind::kSilentJointBoard || k == FaultKind::kBoardReset ||
         k == FaultKind::kOverCurrent || k == FaultKind::kEncoderJump ||
         k == FaultKind::kEncoderOutOfRange;
}

// The keys of `where` and `parameters` a kind takes, and which of them it requires.
struct Keys {
  std::vector<const char*> allowed, required;
};

Keys where_keys(FaultKind k) {
  if (is_frame_fault(k)) return {{"bus", "direction", "id_mask", "id_match"}, {"bus"}};
  if (is_joint_fault(k)) return {{"joint"}, {"joint"}};
  switch (k) {
    case FaultKind::kFtSpike:
    case FaultKind::kFtLoss:
      return {{"sensor"}, {"sensor"}};
    case FaultKind::kImuLoss:
      return {{"sensor"}, {}};
    case FaultKind::kBusOff:
      return {{"bus", "node"}, {"bus"}};
    case FaultKind::kBabblingNode:
      return {{"bus"}, {"bus"}};
    default:
      return {{}, {}};
  }
}

Keys parameter_keys(FaultKind k) {
  switch (k) {
    case FaultKind::kFrameLoss:
    case FaultKind::kDuplicatedFrames:
    case FaultKind::kCorruptPayload:
    case FaultKind::kWrongDlc:
      return {{"probability", "seed"}, {"probability"}};
    case FaultKind::kLossBurst:
      return {{"burst_cycles", "burst_period_cycles"}, {"burst_cycles", "burst_period_cycles"}};
    case FaultKind::kLateFrames:
      return {{"delay_cycles"}, {"delay_cycles"}};
    case FaultKind::kEncoderJump:
      return {{"offset_rad"}, {"offset_rad"}};
    case FaultKind::kEncoderOutOfRange:
      return {{"beyond_limit_rad"}, {"beyond_limit_rad"}};
    case FaultKind::kFtSpike:
      return {{"force_N", "torque_Nm", "frames"}, {}};
    case FaultKind::kBabblingNode:
      return {{"id", "frames_per_cycle"}, {}};
    case FaultKind::kControllerOverrun:
      return {{"overrun_cycles"}, {"overrun_cycles"}};
    default:
      return {{}, {}};
  }
}

// A map with only `keys.allowed`, every one of `keys.required` present (node absent: an empty
// map).
void check_section(const Reader& r, const YAML::Node& parent, const YAML::Node& node,
                   const std::string& path, const Keys& keys, const std::string& kind) {
  if (!node.IsDefined() || node.IsNull()) {
    if (!keys.required.empty()) {
      r.fail(node.IsDefined() ? node : parent, path, "nothing",
             "a map with " + yaml::join(keys.required) + " (fault " + kind + ")");
    }
    return;
  }
  if (keys.allowed.empty()) {
    if (!node.IsMap() || node.size() != 0) {
      r.fail(node, path, Reader::describe(node), "nothing: fault " + kind + " takes no " + path);
    }
    return;
  }
  if (!node.IsMap()) {
    r.fail(node, path, Reader::describe(node), "a map with keys " + yaml::join(keys.allowed));
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Reader::describe(kv.first);
    bool ok = false;
    for (const char* a : keys.allowed) ok = ok || key == a;
    if (!ok) {
      r.fail(kv.first, Reader::child(path, key), "unknown key '" + key + "'",
             "one of " + yaml::join(keys.allowed) + " (fault " + kind + ")");
    }
  }
  for (const char* q : keys.required) {
    if (!node[q].IsDefined()) {
      r.fail(node, Reader::child(path, q), "nothing",
             std::string("a value (fault ") + kind + " needs " + path + "." + q + ")");
    }
  }
}

std::string names_of(const std::vector<std::string>& v) { return yaml::join(v); }

int bus_index(const Reader& r, const YAML::Node& n, const std::string& path,
              const firmware_if::Topology& t, bool all_allowed, std::string& name) {
  name = r.text(n, path);
  if (all_allowed && name == "all") return -1;
  std::vector<std::string> names;
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    if (t.buses[b].name == name) return static_cast<int>(b);
    names.push_back(t.buses[b].name);
  }
  r.fail(
      n, path, "unknown bus '" + name + "'",
      std::string(all_allowed ? "all or " : "") + "a bus of " + t.source + ": " + names_of(names));
}

int integer_in(const Reader& r, const YAML::Node& n, const std::string& path, int lo, int hi) {
  const int x = r.integer_at_least(n, path, lo);
  if (x > hi) {
    r.fail(n, path, Reader::describe(n),
           "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return x;
}

void read_where(const Reader& r, const YAML::Node& n, FaultScenario& s,
                const firmware_if::Topology& t) {
  FaultTarget& w = s.where;
  const FaultKind k = s.kind;
  optional(n, "bus", [&](auto& x) {
    w.bus_index = bus_index(r, x, "where.bus", t, is_frame_fault(k), w.bus);
  });
  optional(n, "direction", [&](auto& x) {
    const std::string d = r.text(x, "where.direction");
    if (d == "to_host") {
      w.direction = FrameDirection::kToHost;
    } else if (d == "to_boards") {
      w.direction = FrameDirection::kToBoards;
    } else if (d == "both") {
      w.direction = FrameDirection::kBoth;
    } else {
      r.fail(x, "where.direction", Reader::describe(x), "to_host, to_boards or both");
    }
  });
  optional(n, "id_mask", [&](auto& x) {
    w.id_mask = static_cast<std::uint16_t>(integer_in(r, x, "where.id_mask", 0, 0x7FF));
  });
  optional(n, "id_match", [&](auto& x) {
    w.id_match = static_cast<std::uint16_t>(integer_in(r, x, "where.id_match", 0, 0x7FF));
  });
  if ((w.id_match & ~w.id_mask) != 0) {
    r.fail(n["id_match"], "where.id_match", Reader::describe(n["id_match"]),
           "bits only where where.id_mask has them (no frame could match)");
  }
  optional(n, "joint", [&](auto& x) {
    w.joint = r.text(x, "where.joint");
    w.joint_index = model::joint_index(w.joint);
    if (w.joint_index < 0) {
      std::vector<std::string> names(std::begin(model::kJointNames), std::end(model::kJointNames));
      r.fail(x, "where.joint", "unknown joint '" + w.joint + "'", "one of " + names_of(names));
    }
  });
  if (k == FaultKind::kImuLoss) w.sensor = "imu";
  optional(n, "sensor", [&](auto& x) {
    w.sensor = r.text(x, "where.sensor");
    const bool ft = k == FaultKind::kFtSpike || k == FaultKind::kFtLoss;
    if (ft && w.sensor == "l_foot_ft") {
      w.sensor_id = firmware_if::Sensor::kLeftFootFt;
    } else if (ft && w.sensor == "r_foot_ft") {
      w.sensor_id = firmware_if::Sensor::kRightFootFt;
    } else if (!ft && w.sensor == "imu") {
      w.sensor_id = firmware_if::Sensor::kImu;
    } else {
      r.fail(x, "where.sensor", "'" + w.sensor + "'", ft ? "l_foot_ft or r_foot_ft" : "imu");
    }
  });
  optional(n, "node", [&](auto& x) {
    w.node = r.text(x, "where.node");
    if (w.node == "host") return;
    std::vector<std::string> names{"host"};
    for (const firmware_if::BoardConfig& b :
         t.buses[static_cast<std::size_t>(w.bus_index)].boards) {
      if (b.name == w.node) return;
      names.push_back(b.name);
    }
    r.fail(x, "where.node", "'" + w.node + "', not on bus '" + w.bus + "'",
           "one of " + names_of(names));
  });
}

void read_parameters(const Reader& r, const YAML::Node& root, FaultScenario& s) {
  FaultParameters& p = s.parameters;
  const bool given = root["parameters"].IsDefined() && root["parameters"].IsMap();
  const YAML::Node n = given ? root["parameters"] : YAML::Node(YAML::NodeType::Map);
  optional(n, "probability", [&](auto& x) {
    p.probability = r.number(x, "parameters.probability", "a probability in (0, 1]");
    if (!(p.probability > 0.0 && p.probability <= 1.0)) {
      r.fail(x, "parameters.probability", Reader::describe(x), "a probability in (0, 1]");
    }
  });
  optional(n, "seed", [&](auto& x) { p.seed = r.unsigned_integer(x, "parameters.seed"); });
  optional(n, "burst_cycles",
           [&](auto& x) { p.burst_cycles = r.integer_at_least(x, "parameters.burst_cycles", 1); });
  optional(n, "burst_period_cycles", [&](auto& x) {
    p.burst_period_cycles =
        r.integer_at_least(x, "parameters.burst_period_cycles", p.burst_cycles + 1);
  });
  optional(n, "delay_cycles",
           [&](auto& x) { p.delay_cycles = r.integer_at_least(x, "parameters.delay_cycles", 1); });
  optional(n, "offset_rad", [&](auto& x) {
    p.offset_rad = r.number(x, "parameters.offset_rad", "a non-zero angle (rad)");
    if (p.offset_rad == 0.0) {
      r.fail(x, "parameters.offset_rad", Reader::describe(x), "a non-zero angle (rad)");
    }
  });
  optional(n, "beyond_limit_rad",
           [&](auto& x) { p.beyond_limit_rad = r.positive(x, "parameters.beyond_limit_rad"); });
  auto vec = [&](const YAML::Node& x, const std::string& path, std::array<double, 3>& out) {
    const model::Vec3 v = r.vec3(x, path);
    for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(i)] = v[i];
  };
  optional(n, "force_N", [&](auto& x) { vec(x, "parameters.force_N", p.force_N); });
  optional(n, "torque_Nm", [&](auto& x) { vec(x, "parameters.torque_Nm", p.torque_Nm); });
  optional(n, "frames", [&](auto& x) { p.frames = r.integer_at_least(x, "parameters.frames", 1); });
  optional(n, "id", [&](auto& x) {
    p.id = static_cast<std::uint16_t>(integer_in(r, x, "parameters.id", 0, 0x7FF));
  });
  optional(n, "frames_per_cycle", [&](auto& x) {
    p.frames_per_cycle = r.integer_at_least(x, "parameters.frames_per_cycle", 1);
  });
  optional(n, "overrun_cycles", [&](auto& x) {
    p.overrun_cycles = r.integer_at_least(x, "parameters.overrun_cycles", 1);
  });
  if (s.kind == FaultKind::kFtSpike) {
    bool any = false;
    for (int i = 0; i < 3; ++i) {
      any = any || p.force_N[static_cast<std::size_t>(i)] != 0.0 ||
            p.torque_Nm[static_cast<std::size_t>(i)] != 0.0;
    }
    if (!any) {
      r.fail(given ? root["parameters"] : root, "parameters", "no force_N or torque_Nm",
             "a non-zero spike in force_N or torque_Nm");
    }
  }
}

void read_when(const Reader& r, const YAML::Node& n, FaultWhen& w, double period_s) {
  r.check_map(n, "when", {"from", "start_s", "duration_s", "duration_cycles"});
  optional(n, "from", [&](auto& x) {
    const std::string f = r.text(x, "when.from");
    if (f == "run") {
      w.from = FaultClock::kRun;
    } else if (f == "push") {
      w.from = FaultClock::kPush;
    } else {
      r.fail(x, "when.from", Reader::describe(x),
             "run (from the start of the run) or push (from the push's start)");
    }
  });
  optional(n, "start_s", [&](auto& x) {
    w.start_s = w.from == FaultClock::kRun ? r.non_negative(x, "when.start_s")
                                           : r.number(x, "when.start_s", "a time (s)");
  });
  if (n["duration_s"].IsDefined() && n["duration_cycles"].IsDefined()) {
    r.fail(n["duration_cycles"], "when.duration_cycles", "both duration_s and duration_cycles",
           "one of them (or neither: to the end of the run)");
  }
  optional(n, "duration_s", [&](auto& x) { w.duration_s = r.positive(x, "when.duration_s"); });
  optional(n, "duration_cycles", [&](auto& x) {
    w.duration_cycles = r.integer_at_least(x, "when.duration_cycles", 1);
    w.duration_s = w.duration_cycles * period_s;
  });
}

void read_expect(const Reader& r, const YAML::Node& root, FaultExpectation& e) {
  const YAML::Node n = root["expect"];
  if (!n.IsDefined()) {
    r.fail(root, "expect", "nothing", "a map with reaction and recovers");
  }
  r.check_map(n, "expect", {"reaction", "recovers", "detection_bound_s"});
  if (!n["reaction"].IsDefined()) {
    r.fail(n, "expect.reaction", "nothing", "ride_through, degrade or safe_stop");
  }
  const std::string reaction = r.text(n["reaction"], "expect.reaction");
  if (reaction == "ride_through") {
    e.reaction = FaultReaction::kRideThrough;
  } else if (reaction == "degrade") {
    e.reaction = FaultReaction::kDegrade;
  } else if (reaction == "safe_stop") {
    e.reaction = FaultReaction::kSafeStop;
  } else {
    r.fail(n["reaction"], "expect.reaction", Reader::describe(n["reaction"]),
           "ride_through, degrade or safe_stop");
  }
  if (!n["recovers"].IsDefined()) {
    r.fail(n, "expect.recovers", "nothing",
           "true or false (whether the push experiment must still recover)");
  }
  e.recovers = r.boolean(n["recovers"], "expect.recovers");
  if (e.recovers && e.reaction == FaultReaction::kSafeStop) {
    r.fail(n["recovers"], "expect.recovers", "true with reaction safe_stop",
           "false (the safe stop does not recover the push: docs/decisions.md)");
  }
  optional(n, "detection_bound_s",
           [&](auto& x) { e.detection_bound_s = r.positive(x, "expect.detection_bound_s"); });
}

}  // namespace

const char* fault_kind_name(FaultKind kind) noexcept {
  const auto i = static_cast<std::size_t>(kind);
  return i < kKindNames.size() ? kKindNames[i] : "unknown";
}

const char* fault_reaction_name(FaultReaction reaction) noexcept {
  switch (reaction) {
    case FaultReaction::kRideThrough:
      return "ride_through";
    case FaultReaction::kDegrade:
      return "degrade";
    case FaultReaction::kSafeStop:
      return "safe_stop";
  }
  return "unknown";
}

FaultScenario parse_fault_scenario(const std::string& yaml_text, const std::string& source,
                                   const firmware_if::Topology& topology) {
  const Reader r(source);
  const YAML::Node root = yaml::load_document(yaml_text, source);
  r.check_map(root, "", {"name", "description", "fault", "where", "when", "parameters", "expect"});
  FaultScenario s;
  s.source = source;
  if (!root["name"].IsDefined()) r.fail(root, "name", "nothing", "the scenario's name");
  s.name = r.text(root["name"], "name");
  if (s.name.empty()) r.fail(root["name"], "name", "an empty name", "the scenario's name");
  optional(root, "description", [&](auto& x) { s.description = r.text(x, "description"); });
  if (!root["fault"].IsDefined()) {
    r.fail(root, "fault", "nothing", "one of " + yaml::join(kKindNames));
  }
  const std::string kind = r.text(root["fault"], "fault");
  bool known = false;
  for (std::size_t i = 0; i < kKindNames.size(); ++i) {
    if (kind == kKindNames[i]) {
      s.kind = static_cast<FaultKind>(i);
      known = true;
    }
  }
  if (!known) {
    r.fail(root["fault"], "fault", "unknown fault '" + kind + "'",
           "one of " + yaml::join(kKindNames));
  }
  check_section(r, root, root["where"], "where", where_keys(s.kind), kind);
  if (root["where"].IsDefined() && root["where"].IsMap()) read_where(r, root["where"], s, topology);
  check_section(r, root, root["parameters"], "parameters", parameter_keys(s.kind), kind);
  read_parameters(r, root, s);
  optional(root, "when", [&](auto& n) { read_when(r, n, s.when, 1.0 / topology.control_rate_hz); });
  read_expect(r, root, s.expect);
  return s;
}

FaultScenario load_fault_scenario(const std::string& path, const firmware_if::Topology& topology) {
  FaultScenario s = parse_fault_scenario(
      yaml::read_text_file(path, "fault scenario file (YAML, docs/FAULTS.md)"), path, topology);
  const std::string stem = std::filesystem::path(path).stem().string();
  if (s.name != stem) {
    const YAML::Node root = YAML::Load(yaml::read_text_file(path, "fault scenario file"));
    Reader(path).fail(root["name"], "name", "'" + s.name + "'",
                      "the file's own name '" + stem + "' (one file per fault)");
  }
  return s;
}

}  // namespace icub::hil
