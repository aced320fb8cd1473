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
  return r.integer_in(n, path, lo, hi);
}

void read_where(const Reader& r, const YAML::Node& n, FaultKind k, FaultTarget& w,
                const firmware_if::Topology& t, const std::string& p) {
  optional(n, "bus", [&](auto& x) {
    w.bus_index = bus_index(r, x, p + "where.bus", t, is_frame_fault(k), w.bus);
  });
  optional(n, "direction", [&](auto& x) {
    const std::string d = r.text(x, p + "where.direction");
    if (d == "to_host") {
      w.direction = FrameDirection::kToHost;
    } else if (d == "to_boards") {
      w.direction = FrameDirection::kToBoards;
    } else if (d == "both") {
      w.direction = FrameDirection::kBoth;
    } else {
      r.fail(x, p + "where.direction", Reader::describe(x), "to_host, to_boards or both");
    }
  });
  optional(n, "id_mask", [&](auto& x) {
    w.id_mask = static_cast<std::uint16_t>(integer_in(r, x, p + "where.id_mask", 0, 0x7FF));
  });
  optional(n, "id_match", [&](auto& x) {
    w.id_match = static_cast<std::uint16_t>(integer_in(r, x, p + "where.id_match", 0, 0x7FF));
  });
  if ((w.id_match & ~w.id_mask) != 0) {
    r.fail(n["id_match"], p + "where.id_match", Reader::describe(n["id_match"]),
           "bits only where where.id_mask has them (no frame could match)");
  }
  optional(n, "joint", [&](auto& x) {
    w.joint = r.text(x, p + "where.joint");
    w.joint_index = model::joint_index(w.joint);
    if (w.joint_index < 0) {
      std::vector<std::string> names(std::begin(model::kJointNames), std::end(model::kJointNames));
      r.fail(x, p + "where.joint", "unknown joint '" + w.joint + "'", "one of " + names_of(names));
    }
  });
  if (k == FaultKind::kImuLoss) w.sensor = "imu";
  optional(n, "sensor", [&](auto& x) {
    w.sensor = r.text(x, p + "where.sensor");
    const bool ft = k == FaultKind::kFtSpike || k == FaultKind::kFtLoss;
    if (ft && w.sensor == "l_foot_ft") {
      w.sensor_id = firmware_if::Sensor::kLeftFootFt;
    } else if (ft && w.sensor == "r_foot_ft") {
      w.sensor_id = firmware_if::Sensor::kRightFootFt;
    } else if (!ft && w.sensor == "imu") {
      w.sensor_id = firmware_if::Sensor::kImu;
    } else {
      r.fail(x, p + "where.sensor", "'" + w.sensor + "'", ft ? "l_foot_ft or r_foot_ft" : "imu");
    }
  });
  optional(n, "node", [&](auto& x) {
    w.node = r.text(x, p + "where.node");
    if (w.node == "host") return;
    std::vector<std::string> names{"host"};
    for (const firmware_if::BoardConfig& b :
         t.buses[static_cast<std::size_t>(w.bus_index)].boards) {
      if (b.name == w.node) return;
      names.push_back(b.name);
    }
    r.fail(x, p + "where.node", "'" + w.node + "', not on bus '" + w.bus + "'",
           "one of " + names_of(names));
  });
}

void read_parameters(const Reader& r, const YAML::Node& root, FaultKind kind, FaultParameters& p,
                     const std::string& prefix) {
  const bool given = root["parameters"].IsDefined() && root["parameters"].IsMap();
  const YAML::Node n = given ? root["parameters"] : YAML::Node(YAML::NodeType::Map);
  optional(n, "probability", [&](auto& x) {
    p.probability = r.positive(x, prefix + "parameters.probability", 1.0, "(a probability)");
  });
  optional(n, "seed", [&](auto& x) { p.seed = r.unsigned_integer(x, prefix + "parameters.seed"); });
  optional(n, "burst_cycles", [&](auto& x) {
    p.burst_cycles = r.integer_in(x, prefix + "parameters.burst_cycles", 1, 1000000);
  });
  optional(n, "burst_period_cycles", [&](auto& x) {
    p.burst_period_cycles =
        r.integer_in(x, prefix + "parameters.burst_period_cycles", p.burst_cycles + 1, 10000000);
  });
  optional(n, "delay_cycles", [&](auto& x) {
    p.delay_cycles = r.integer_in(x, prefix + "parameters.delay_cycles", 1, 100000);
  });
  optional(n, "offset_rad", [&](auto& x) {
    p.offset_rad = r.number(x, prefix + "parameters.offset_rad", -10.0, 10.0, "rad, not 0");
    if (p.offset_rad == 0.0) {
      r.fail(x, prefix + "parameters.offset_rad", Reader::describe(x), "a non-zero angle (rad)");
    }
  });
  optional(n, "beyond_limit_rad", [&](auto& x) {
    p.beyond_limit_rad = r.positive(x, prefix + "parameters.beyond_limit_rad", 10.0, "rad");
  });
  auto vec = [&](const YAML::Node& x, const std::string& path, std::array<double, 3>& out) {
    const model::Vec3 v = r.vec3(x, path, 1e4);
    for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(i)] = v[i];
  };
  optional(n, "force_N", [&](auto& x) { vec(x, prefix + "parameters.force_N", p.force_N); });
  optional(n, "torque_Nm", [&](auto& x) { vec(x, prefix + "parameters.torque_Nm", p.torque_Nm); });
  optional(n, "frames",
           [&](auto& x) { p.frames = r.integer_in(x, prefix + "parameters.frames", 1, 1000000); });
  optional(n, "id", [&](auto& x) {
    p.id = static_cast<std::uint16_t>(integer_in(r, x, prefix + "parameters.id", 0, 0x7FF));
  });
  optional(n, "frames_per_cycle", [&](auto& x) {
    p.frames_per_cycle = r.integer_in(x, prefix + "parameters.frames_per_cycle", 1, 1000);
  });
  optional(n, "overrun_cycles", [&](auto& x) {
    p.overrun_cycles = r.integer_in(x, prefix + "parameters.overrun_cycles", 1, 100000);
  });
  if (kind == FaultKind::kFtSpike) {
    bool any = false;
    for (int i = 0; i < 3; ++i) {
      any = any || p.force_N[static_cast<std::size_t>(i)] != 0.0 ||
            p.torque_Nm[static_cast<std::size_t>(i)] != 0.0;
    }
    if (!any) {
      r.fail(given ? root["parameters"] : root, prefix + "parameters", "no force_N or torque_Nm",
             "a non-zero spike in force_N or torque_Nm");
    }
  }
}

void read_when(const Reader& r, const YAML::Node& n, FaultWhen& w, double period_s,
               const std::string& p) {
  r.check_map(n, p + "when", {"from", "start_s", "duration_s", "duration_cycles"});
  optional(n, "from", [&](auto& x) {
    const std::string f = r.text(x, p + "when.from");
    if (f == "run") {
      w.from = FaultClock::kRun;
    } else if (f == "push") {
      w.from = FaultClock::kPush;
    } else if (f == "trigger") {
      w.from = FaultClock::kTrigger;
    } else if (f == "touchdown") {
      w.from = FaultClock::kTouchdown;
    } else {
      r.fail(x, p + "when.from", Reader::describe(x),
             "run (from the start of the run), push (from the push's start), trigger or "
             "touchdown (from the step's)");
    }
  });
  optional(n, "start_s", [&](auto& x) {
    w.start_s = w.from == FaultClock::kRun ? r.non_negative(x, p + "when.start_s", 3600.0, "s")
                                           : r.number(x, p + "when.start_s", -3600.0, 3600.0, "s");
  });
  if (n["duration_s"].IsDefined() && n["duration_cycles"].IsDefined()) {
    r.fail(n["duration_cycles"], p + "when.duration_cycles", "both duration_s and duration_cycles",
           "one of them (or neither: to the end of the run)");
  }
  optional(n, "duration_s",
           [&](auto& x) { w.duration_s = r.positive(x, p + "when.duration_s", 3600.0, "s"); });
  optional(n, "duration_cycles", [&](auto& x) {
    w.duration_cycles = r.integer_in(x, p + "when.duration_cycles", 1, 10000000);
    w.duration_s = w.duration_cycles * period_s;
  });
}

void read_outcome(const Reader& r, const YAML::Node& n, FaultExpectation& e) {
  const char* expected = "standing, crane or not_capturable (docs/FAULTS.md, the matrix)";
  if (!n["outcome"].IsDefined()) r.fail(n, "expect.outcome", "nothing", expected);
  const std::string o = r.text(n["outcome"], "expect.outcome");
  if (o == "standing") {
    e.outcome = FaultOutcome::kStanding;
  } else if (o == "crane") {
    e.outcome = FaultOutcome::kCrane;
  } else if (o == "not_capturable") {
    e.outcome = FaultOutcome::kNotCapturable;
  } else {
    r.fail(n["outcome"], "expect.outcome", Reader::describe(n["outcome"]), expected);
  }
  if (e.recovers && e.outcome != FaultOutcome::kStanding) {
    r.fail(n["recovers"], "expect.recovers", std::string("true with outcome ") + o,
           "false (a recovered push ends standing)");
  }
  optional(n, "judge_after_s", [&](const YAML::Node& x) {
    e.judge_after_s = r.positive(x, "expect.judge_after_s", 600.0, "s");
    if (e.judge_after_s < 1.0 || !std::isfinite(e.judge_after_s)) {
      r.fail(x, "expect.judge_after_s", Reader::describe(x),
             "a finite number >= 1 (s: standing needs a second of slow CoM, sim/standing.hpp)");
    }
  });
}

void read_expect(const Reader& r, const YAML::Node& root, FaultExpectation& e) {
  const YAML::Node n = root["expect"];
  if (!n.IsDefined()) {
    r.fail(root, "expect", "nothing", "a map with reaction, recovers and outcome");
  }
  r.check_map(n, "expect",
              {"reaction", "recovers", "detection_bound_s", "outcome", "judge_after_s"});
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
  optional(n, "detection_bound_s", [&](auto& x) {
    e.detection_bound_s = r.positive(x, "expect.detection_bound_s", 60.0, "s");
  });
  read_outcome(r, n, e);
}

FaultKind read_kind(const Reader& r, const YAML::Node& map, const std::string& p) {
  if (!map["fault"].IsDefined()) {
    r.fail(map, p + "fault", "nothing", "one of " + yaml::join(kKindNames));
  }
  const std::string kind = r.text(map["fault"], p + "fault");
  for (std::size_t i = 0; i < kKindNames.size(); ++i) {
    if (kind == kKindNames[i]) return static_cast<FaultKind>(i);
  }
  r.fail(map["fault"], p + "fault", "unknown fault '" + kind + "'",
         "one of " + yaml::join(kKindNames));
}

// One fault's where, parameters and when, from the file's top level (p "") or an also entry.
void read_fault(const Reader& r, const YAML::Node& map, const std::string& p, FaultKind k,
                FaultTarget& where, FaultWhen& when, FaultParameters& parameters,
                const firmware_if::Topology& t) {
  const std::string kind = kKindNames[static_cast<std::size_t>(k)];
  check_section(r, map, map["where"], p + "where", where_keys(k), kind);
  if (map["where"].IsDefined() && map["where"].IsMap()) read_where(r, map["where"], k, where, t, p);
  check_section(r, map, map["parameters"], p + "parameters", parameter_keys(k), kind);
  read_parameters(r, map, k, parameters, p);
  optional(map, "when", [&](auto& n) { read_when(r, n, when, 1.0 / t.control_rate_hz, p); });
}

void read_also(const Reader& r, const YAML::Node& root, FaultScenario& s,
               const firmware_if::Topology& t) {
  const YAML::Node list = root["also"];
  if (!list.IsDefined()) return;
  if (!list.IsSequence() || list.size() == 0) {
    r.fail(list, "also", Reader::describe(list), "a non-empty list of faults");
  }
  int frame_faults = is_frame_fault(s.kind) ? 1 : 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = "also[" + std::to_string(i) + "].";
    const YAML::Node n = list[i];
    r.check_map(n, "also[" + std::to_string(i) + "]",
                {"fault", "where", "when", "parameters", "detection_bound_s"});
    FaultSpec f;
    f.kind = read_kind(r, n, p);
    if (is_frame_fault(f.kind) && ++frame_faults > 1) {
      r.fail(n["fault"], p + "fault", "a second frame fault",
             "at most one frame fault per scenario (the host's fault decorator on a bus takes "
             "one set of frame faults)");
    }
    read_fault(r, n, p, f.kind, f.where, f.when, f.parameters, t);
    optional(n, "detection_bound_s", [&](auto& x) {
      f.detection_bound_s = r.positive(x, p + "detection_bound_s", 60.0, "s");
    });
    s.also.push_back(f);
  }
}

}  // namespace

bool is_frame_fault_kind(FaultKind kind) noexcept { return is_frame_fault(kind); }

std::size_t fault_count(const FaultScenario& s) noexcept { return 1 + s.also.size(); }

FaultScenario single_fault(const FaultScenario& s, std::size_t k) {
  FaultScenario one = s;
  one.also.clear();
  if (k == 0) return one;
  const FaultSpec& f = s.also.at(k - 1);
  one.kind = f.kind;
  one.where = f.where;
  one.when = f.when;
  one.parameters = f.parameters;
  one.expect.detection_bound_s = f.detection_bound_s;
  return one;
}

const char* fault_clock_name(FaultClock clock) noexcept {
  switch (clock) {
    case FaultClock::kRun:
      return "run";
    case FaultClock::kPush:
      return "push";
    case FaultClock::kTrigger:
      return "trigger";
    case FaultClock::kTouchdown:
      return "touchdown";
  }
  return "unknown";
}

const char* fault_outcome_name(FaultOutcome outcome) noexcept {
  switch (outcome) {
    case FaultOutcome::kStanding:
      return "standing";
    case FaultOutcome::kCrane:
      return "crane";
    case FaultOutcome::kNotCapturable:
      return "not_capturable";
  }
  return "unknown";
}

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
  r.check_map(root, "",
              {"name", "description", "fault", "where", "when", "parameters", "also", "expect"});
  FaultScenario s;
  s.source = source;
  if (!root["name"].IsDefined()) r.fail(root, "name", "nothing", "the scenario's name");
  s.name = r.text(root["name"], "name");
  if (s.name.empty()) r.fail(root["name"], "name", "an empty name", "the scenario's name");
  optional(root, "description", [&](auto& x) { s.description = r.text(x, "description"); });
  s.kind = read_kind(r, root, "");
  read_fault(r, root, "", s.kind, s.where, s.when, s.parameters, topology);
  read_also(r, root, s, topology);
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
