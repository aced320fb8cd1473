#include "firmware_if/topology.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include "firmware_if/can_frame.hpp"
#include "firmware_if/yaml_reader.hpp"

namespace icub::firmware_if {
namespace {

using yaml::optional;
using yaml::Reader;

constexpr double kMaxBitrate_bps = 1e6;              // classical CAN
constexpr std::size_t kMaxInterfaceNameLength = 15;  // IFNAMSIZ - 1
constexpr const char* kInterfaceNameRule =
    "a Linux interface name: 1-15 characters (IFNAMSIZ - 1), no whitespace, '/', ':' or control "
    "characters, not '.' or '..', not starting with '-'";

int joint_index(const std::string& name) {
  for (int j = 0; j < model::kNumJoints; ++j)
    if (name == model::kJointNames[j]) return j;
  return -1;
}

std::string joint_names() {
  std::string s;
  for (int j = 0; j < model::kNumJoints; ++j)
    s += (j ? ", " : "") + std::string(model::kJointNames[j]);
  return s;
}

// A rate in (0, control rate]: a board cannot send a stream faster than the host reads it.
double rate(const Reader& r, const YAML::Node& n, const std::string& path, double control_hz) {
  const double x = r.positive(n, path, 1e6, "Hz");
  if (x > control_hz) {
    r.fail(n, path, Reader::describe(n),
           "a rate in (0, " + yaml::format_number(control_hz) +
               "] Hz (at most the control rate)");
  }
  return x;
}

void read_joint_defaults(const Reader& r, const YAML::Node& n, double control_hz,
                         JointBoardConfig& d) {
  r.check_map(n, "joint_defaults",
              {"feedback_hz", "status_hz", "status_sporadic_max_hz", "watchdog_s"});
  optional(n, "feedback_hz",
           [&](auto& x) { d.feedback_hz = rate(r, x, "joint_defaults.feedback_hz", control_hz); });
  optional(n, "status_hz",
           [&](auto& x) { d.status_hz = rate(r, x, "joint_defaults.status_hz", control_hz); });
  optional(n, "status_sporadic_max_hz", [&](auto& x) {
    d.status_sporadic_max_hz =
        r.non_negative(x, "joint_defaults.status_sporadic_max_hz", 1e5, "Hz");
  });
  optional(n, "watchdog_s",
           [&](auto& x) { d.watchdog_s = r.positive(x, "joint_defaults.watchdog_s", 10.0, "s"); });
}

// The rates a board leaves to the defaults fit the control rate too (rate() checks those given).
void check_defaults_fit(const Reader& r, const YAML::Node& board, const std::string& path,
                        std::initializer_list<std::pair<const char*, double>> rates,
                        double control_hz) {
  for (const auto& [key, hz] : rates) {
    if (hz > control_hz) {
      r.fail(board, path + "." + key,
             "nothing (the default " + yaml::format_number(hz) + " Hz)",
             "a rate in (0, " + yaml::format_number(control_hz) +
                 "] Hz (at most the control rate)");
    }
  }
}

BoardConfig read_board(const Reader& r, const YAML::Node& n, const std::string& path,
                       double control_hz, const JointBoardConfig& joint_defaults) {
  BoardConfig b;
  if (!n.IsMap())
    r.fail(n, path, Reader::describe(n), "a map with address and one of joint, strain, inertial");
  const int kinds = (n["joint"].IsDefined() ? 1 : 0) + (n["strain"].IsDefined() ? 1 : 0) +
                    (n["inertial"].IsDefined() ? 1 : 0);
  if (kinds != 1) {
    r.fail(n, path, kinds == 0 ? "none of joint, strain, inertial" : "more than one of them",
           "exactly one of joint (a joint name), strain (l_foot_ft, r_foot_ft) or inertial (imu)");
  }
  if (!n["address"].IsDefined()) r.fail(n, path + ".address", "nothing", "an address 1-14");
  const YAML::Node a = n["address"];
  const int address = r.integer_in(a, path + ".address", 1, 1000);
  if (address > kMaxBoardAddress)
    r.fail(a, path + ".address", Reader::describe(a),
           "an address 1-14 (0 is the host, 15 broadcast)");
  b.address = static_cast<std::uint8_t>(address);

  if (n["joint"].IsDefined()) {
    r.check_map(
        n, path,
        {"address", "joint", "feedback_hz", "status_hz", "status_sporadic_max_hz", "watchdog_s"});
    b.kind = BoardKind::kJoint;
    b.name = r.text(n["joint"], path + ".joint");
    b.joint = joint_defaults;
    b.joint.joint = joint_index(b.name);
    if (b.joint.joint < 0) {
      r.fail(n["joint"], path + ".joint", "unknown joint '" + b.name + "'",
             "one of " + joint_names());
    }
    // The setpoint frame has four words, for addresses 1-4.
    if (address > 4) {
      r.fail(a, path + ".address", Reader::describe(a),
             "1-4 for a joint board (it reads word address-1 of the four-word setpoint frame)");
    }
    optional(n, "feedback_hz",
             [&](auto& x) { b.joint.feedback_hz = rate(r, x, path + ".feedback_hz", control_hz); });
    optional(n, "status_hz",
             [&](auto& x) { b.joint.status_hz = rate(r, x, path + ".status_hz", control_hz); });
    optional(n, "status_sporadic_max_hz", [&](auto& x) {
      b.joint.status_sporadic_max_hz =
          r.non_negative(x, path + ".status_sporadic_max_hz", 1e5, "Hz");
    });
    optional(n, "watchdog_s",
             [&](auto& x) { b.joint.watchdog_s = r.positive(x, path + ".watchdog_s", 10.0, "s"); });
    check_defaults_fit(r, n, path,
                       {{"feedback_hz", b.joint.feedback_hz}, {"status_hz", b.joint.status_hz}},
                       control_hz);
  } else if (n["strain"].IsDefined()) {
    r.check_map(n, path,
                {"address", "strain", "rate_hz", "force_full_scale_N", "torque_full_scale_Nm"});
    b.kind = BoardKind::kStrain;
    b.name = r.text(n["strain"], path + ".strain");
    if (b.name == "l_foot_ft") {
      b.strain.sensor = Sensor::kLeftFootFt;
    } else if (b.name == "r_foot_ft") {
      b.strain.sensor = Sensor::kRightFootFt;
    } else {
      r.fail(n["strain"], path + ".strain", "unknown sensor '" + b.name + "'",
             "l_foot_ft or r_foot_ft");
    }
    optional(n, "rate_hz",
             [&](auto& x) { b.strain.rate_hz = rate(r, x, path + ".rate_hz", control_hz); });
    optional(n, "force_full_scale_N", [&](auto& x) {
      b.strain.force_full_scale_N = r.positive(x, path + ".force_full_scale_N", 1e6, "N");
    });
    optional(n, "torque_full_scale_Nm", [&](auto& x) {
      b.strain.torque_full_scale_Nm = r.positive(x, path + ".torque_full_scale_Nm", 1e5, "N m");
    });
    check_defaults_fit(r, n, path, {{"rate_hz", b.strain.rate_hz}}, control_hz);
  } else {
    r.check_map(n, path, {"address", "inertial", "quaternion_hz", "gyro_hz", "accelerometer_hz"});
    b.kind = BoardKind::kInertial;
    b.name = r.text(n["inertial"], path + ".inertial");
    if (b.name != "imu")
      r.fail(n["inertial"], path + ".inertial", "unknown sensor '" + b.name + "'", "imu");
    optional(n, "quaternion_hz", [&](auto& x) {
      b.inertial.quaternion_hz = rate(r, x, path + ".quaternion_hz", control_hz);
    });
    optional(n, "gyro_hz",
             [&](auto& x) { b.inertial.gyro_hz = rate(r, x, path + ".gyro_hz", control_hz); });
    optional(n, "accelerometer_hz", [&](auto& x) {
      b.inertial.accelerometer_hz = rate(r, x, path + ".accelerometer_hz", control_hz);
    });
    check_defaults_fit(r, n, path,
                       {{"quaternion_hz", b.inertial.quaternion_hz},
                        {"gyro_hz", b.inertial.gyro_hz},
                        {"accelerometer_hz", b.inertial.accelerometer_hz}},
                       control_hz);
  }
  return b;
}

// Linux's rules for a network interface name (the kernel's dev_valid_name, plus no control
// characters and no leading '-', which ip(8) would read as an option): "" when `name` obeys
// them, else what breaks them.
std::string interface_name_problem(const std::string& name) {
  if (name.empty()) return "an empty name";
  if (name.size() > kMaxInterfaceNameLength) {
    const bool ascii = std::all_of(name.begin(), name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x80; });
    return std::to_string(name.size()) + (ascii ? " characters" : " bytes");
  }
  if (name == "." || name == "..") return "'" + name + "'";
  if (name[0] == '-') return "a leading '-'";
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    const std::string at = " at character " + std::to_string(i + 1);
    if (c == ' ') return "a space" + at;
    if (c == '\n') return "a newline" + at;
    if (c == '\t' || c == '\v' || c == '\f' || c == '\r') return "whitespace" + at;
    if (c < 0x20 || c == 0x7f) return "a control character" + at;
    if (c == '/') return "'/'" + at;
    if (c == ':') return "':'" + at;
  }
  return "";
}

// `text` quoted, control characters escaped (a name in a message stays on one line).
std::string quoted(const std::string& text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s = "'";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      s += "\\n";
    } else if (c == '\t') {
      s += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      s += "\\x";
      s += kHex[c >> 4];
      s += kHex[c & 0xf];
    } else {
      s += ch;
    }
  }
  return s + "'";
}

BusConfig read_bus(const Reader& r, const YAML::Node& n, const std::string& path, double control_hz,
                   const JointBoardConfig& joint_defaults) {
  r.check_map(
      n, path,
      {"name", "interface", "transport", "bitrate_bps", "load_limit", "polling_hz", "boards"});
  BusConfig bus;
  if (!n["name"].IsDefined()) r.fail(n, path + ".name", "nothing", "the bus's name");
  bus.name = r.text(n["name"], path + ".name");
  if (!n["interface"].IsDefined())
    r.fail(n, path + ".interface", "nothing", "a CAN interface name (can0, vcan0, ...)");
  bus.interface = r.text(n["interface"], path + ".interface");
  optional(n, "transport", [&](auto& x) {
    const std::string t = r.text(x, path + ".transport");
    if (t == "socketcan") {
      bus.transport = BusTransport::kSocketCan;
    } else if (t == "shared_memory") {
      bus.transport = BusTransport::kSharedMemory;
    } else {
      r.fail(x, path + ".transport", "'" + t + "'", "socketcan or shared_memory");
    }
  });
  optional(n, "bitrate_bps", [&](auto& x) {
    bus.bitrate_bps =
        r.number(x, path + ".bitrate_bps", 10000.0, kMaxBitrate_bps, "bit/s (classical CAN)");
    // The interface is brought up at a whole bit rate (icub-controller interfaces, can-up.sh):
    // 500000.5 would be 500000 on the wire and the pre-flight check's mismatch.
    if (bus.bitrate_bps != std::floor(bus.bitrate_bps)) {
      r.fail(x, path + ".bitrate_bps", Reader::describe(x), "a whole number of bit/s");
    }
  });
  optional(n, "load_limit", [&](auto& x) {
    bus.load_limit = r.positive(x, path + ".load_limit", 1.0, "(a fraction of the bitrate)");
  });
  optional(n, "polling_hz",
           [&](auto& x) { bus.polling_hz = r.non_negative(x, path + ".polling_hz", 1e4, "Hz"); });
  // A shared-memory segment's name is checked where it is opened (firmware_if/shared_bus.cpp).
  if (bus.transport == BusTransport::kSocketCan) {
    const std::string problem = interface_name_problem(bus.interface);
    if (!problem.empty()) {
      r.fail(n["interface"], path + ".interface", quoted(bus.interface) + " (" + problem + ")",
             kInterfaceNameRule);
    }
  }
  const YAML::Node boards = n["boards"];
  if (!boards.IsDefined() || !boards.IsSequence() || boards.size() == 0) {
    r.fail(boards.IsDefined() ? boards : n, path + ".boards",
           boards.IsDefined() ? Reader::describe(boards) : "nothing",
           "a list of at least one board");
  }
  std::map<int, std::string> taken;
  for (std::size_t i = 0; i < boards.size(); ++i) {
    const std::string bp = path + ".boards[" + std::to_string(i) + "]";
    BoardConfig b = read_board(r, boards[i], bp, control_hz, joint_defaults);
    const auto [it, fresh] = taken.emplace(b.address, b.name);
    if (!fresh) {
      r.fail(boards[i]["address"], bp + ".address",
             "address " + std::to_string(b.address) + " already used by " + it->second +
                 " on bus '" + bus.name + "'",
             "a free address on this bus (two boards with one address send the same identifiers)");
    }
    bus.boards.push_back(std::move(b));
  }
  return bus;
}

// "bus 'torso' address 1 (line 23)": where a joint or sensor already is.
std::string board_place(const Topology& t, int bus, std::uint8_t address, int line) {
  std::string s = "bus '" + t.buses[static_cast<std::size_t>(bus)].name + "' address " +
                  std::to_string(address);
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s;
}

// The line of each joint's and sensor's board, for messages.
struct BoardLines {
  std::array<int, model::kNumJoints> joints{};
  std::array<int, kNumSensors> sensors{};
};

// Maps the joints and sensors of the last bus of `t` (read from `bus`), each on one board only.
void map_boards(const Reader& r, const YAML::Node& bus, const std::string& path, Topology& t,
                BoardLines& lines) {
  const int bus_index = static_cast<int>(t.buses.size()) - 1;
  const BusConfig& added = t.buses.back();
  for (std::size_t k = 0; k < added.boards.size(); ++k) {
    const BoardConfig& b = added.boards[k];
    const YAML::Node board = bus["boards"][k];
    const std::string bp = path + ".boards[" + std::to_string(k) + "]";
    if (b.kind == BoardKind::kJoint) {
      const auto j = static_cast<std::size_t>(b.joint.joint);
      JointSlot& s = t.joints[j];
      if (s.bus >= 0) {
        r.fail(board["joint"], bp + ".joint",
               "joint '" + b.name + "' already on " +
                   board_place(t, s.bus, s.address, lines.joints[j]),
               "each joint on exactly one board");
      }
      s = {bus_index, static_cast<int>(k), b.address};
      lines.joints[j] = board.Mark().line + 1;
    } else {
      const bool imu = b.kind == BoardKind::kInertial;
      const auto sensor = static_cast<std::size_t>(imu ? Sensor::kImu : b.strain.sensor);
      SensorSlot& s = t.sensors[sensor];
      if (s.bus >= 0) {
        const char* key = imu ? "inertial" : "strain";
        r.fail(board[key], bp + "." + key,
               "sensor '" + b.name + "' already on " +
                   board_place(t, s.bus, s.address, lines.sensors[sensor]),
               "each sensor on exactly one board");
      }
      s = {bus_index, static_cast<int>(k), b.address};
      lines.sensors[sensor] = board.Mark().line + 1;
    }
  }
}

}  // namespace

const char* bus_transport_name(BusTransport t) noexcept {
  return t == BusTransport::kSharedMemory ? "shared_memory" : "socketcan";
}

const char* board_kind_name(BoardKind kind) noexcept {
  switch (kind) {
    case BoardKind::kJoint:
      return "joint";
    case BoardKind::kStrain:
      return "strain";
    case BoardKind::kInertial:
      return "inertial";
  }
  return "unknown";
}

Topology parse_topology(const std::string& yaml_text, const std::string& source) {
  const Reader r(source);
  const YAML::Node root = yaml::load_document(yaml_text, source);
  r.check_map(root, "", {"control_rate_hz", "detection", "joint_defaults", "buses"});
  Topology t;
  t.source = source;
  optional(root, "control_rate_hz",
           [&](auto& x) { t.control_rate_hz = r.number(x, "control_rate_hz", 1.0, 1e4, "Hz"); });
  optional(root, "detection", [&](auto& n) {
    r.check_map(n, "detection", {"silent_after_periods", "stale_after_periods"});
    optional(n, "silent_after_periods", [&](auto& x) {
      t.silent_after_periods = r.integer_in(x, "detection.silent_after_periods", 1, 1000);
    });
    optional(n, "stale_after_periods", [&](auto& x) {
      t.stale_after_periods = r.integer_in(x, "detection.stale_after_periods", 1, 1000);
    });
  });
  JointBoardConfig joint_defaults;
  optional(root, "joint_defaults",
           [&](auto& n) { read_joint_defaults(r, n, t.control_rate_hz, joint_defaults); });

  const YAML::Node buses = root["buses"];
  if (!buses.IsDefined() || !buses.IsSequence() || buses.size() == 0) {
    r.fail(buses.IsDefined() ? buses : root, "buses",
           buses.IsDefined() ? Reader::describe(buses) : "nothing", "a list of at least one bus");
  }
  std::set<std::string> names, interfaces;
  BoardLines lines;
  for (std::size_t i = 0; i < buses.size(); ++i) {
    const std::string path = "buses[" + std::to_string(i) + "]";
    BusConfig bus = read_bus(r, buses[i], path, t.control_rate_hz, joint_defaults);
    if (!names.insert(bus.name).second) {
      r.fail(buses[i]["name"], path + ".name", "'" + bus.name + "' again",
             "a name no other bus has");
    }
    if (!interfaces.insert(bus.interface).second) {
      r.fail(buses[i]["interface"], path + ".interface", "'" + bus.interface + "' again",
             "an interface no other bus uses");
    }
    // Added before its boards are mapped: a joint or sensor twice on this bus names it too.
    t.buses.push_back(std::move(bus));
    map_boards(r, buses[i], path, t, lines);
  }
  std::string unmapped;
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (t.joints[static_cast<std::size_t>(j)].bus < 0)
      unmapped += (unmapped.empty() ? "" : ", ") + std::string(model::kJointNames[j]);
  }
  if (!unmapped.empty()) {
    r.fail(buses, "buses", "no board for " + unmapped,
           "every one of the 23 controlled joints on a board");
  }
  std::string missing;
  for (int s = 0; s < kNumSensors; ++s) {
    if (t.sensors[static_cast<std::size_t>(s)].bus < 0)
      missing +=
          (missing.empty() ? "" : ", ") + std::string(kSensorNames[static_cast<std::size_t>(s)]);
  }
  if (!missing.empty()) {
    r.fail(buses, "buses", "no board for " + missing,
           "boards for l_foot_ft, r_foot_ft (strain) and imu (inertial)");
  }
  return t;
}

Topology load_topology(const std::string& path) {
  return parse_topology(
      yaml::read_text_file(path, "CAN topology file (YAML, firmware_if/topology.hpp)"), path);
}

Topology default_topology() {
  return parse_topology(default_topology_yaml(), default_topology_source());
}

}  // namespace icub::firmware_if
