// firmware_if/topology.hpp: the default topology maps every joint and sensor once and every
// shipped topology loads; each validation rule refuses a broken file with a message naming the
// file, the line, the field and what was expected.
#include "firmware_if/topology.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "firmware_if/yaml_reader.hpp"

namespace icub::firmware_if {
namespace {

TEST(Topology, DefaultMapsEveryJointAndSensorOnce) {
  const Topology t = default_topology();
  EXPECT_EQ(t.control_rate_hz, 1000.0);
  EXPECT_EQ(t.buses.size(), 9u);
  for (int j = 0; j < model::kNumJoints; ++j) {
    const JointSlot& s = t.joints[static_cast<std::size_t>(j)];
    ASSERT_GE(s.bus, 0) << model::kJointNames[j];
    const BoardConfig& b =
        t.buses[static_cast<std::size_t>(s.bus)].boards[static_cast<std::size_t>(s.board)];
    EXPECT_EQ(b.kind, BoardKind::kJoint);
    EXPECT_EQ(b.joint.joint, j);
    EXPECT_EQ(b.name, model::kJointNames[j]);
    EXPECT_GE(b.address, 1);
    EXPECT_LE(b.address, 4) << "joint boards read one of the setpoint frame's four words";
  }
  for (int k = 0; k < kNumSensors; ++k) {
    const SensorSlot& s = t.sensors[static_cast<std::size_t>(k)];
    ASSERT_GE(s.bus, 0) << kSensorNames[static_cast<std::size_t>(k)];
    EXPECT_EQ(
        t.buses[static_cast<std::size_t>(s.bus)].boards[static_cast<std::size_t>(s.board)].name,
        kSensorNames[static_cast<std::size_t>(k)]);
  }
  const BoardConfig& ft = t.buses[static_cast<std::size_t>(t.sensors[0].bus)]
                              .boards[static_cast<std::size_t>(t.sensors[0].board)];
  EXPECT_EQ(ft.kind, BoardKind::kStrain);
  EXPECT_EQ(ft.strain.force_full_scale_N, 1000.0);
  // The joint defaults reach every joint board.
  const BoardConfig& hip = t.buses[static_cast<std::size_t>(t.joints[11].bus)]
                               .boards[static_cast<std::size_t>(t.joints[11].board)];
  EXPECT_EQ(hip.joint.status_hz, 10.0);
  EXPECT_EQ(hip.joint.status_sporadic_max_hz, 100.0);
  EXPECT_EQ(hip.joint.watchdog_s, 0.02);
}

// The default file with one substring replaced; the replaced text must exist.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = default_topology_yaml();
  const std::size_t at = s.find(from);
  if (at == std::string::npos) throw std::logic_error("test edit not found: " + from);
  return s.replace(at, from.size(), to);
}

// The message parse_topology throws for `text`, or "" when it parses.
std::string error_of(const std::string& text) {
  try {
    parse_topology(text, "edited.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, std::initializer_list<const char*> parts) {
  const std::string msg = error_of(text);
  ASSERT_FALSE(msg.empty()) << "accepted";
  EXPECT_EQ(msg.rfind("edited.yaml:", 0), 0u) << msg;  // the file, with line and column
  for (const char* p : parts)
    EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

// The 1-based line of the default file's first line holding `needle`.
int default_line(const std::string& needle) {
  const std::string text = default_topology_yaml();
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) throw std::logic_error("not in the default topology: " + needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// `text` is refused at line `line` (the message starts "edited.yaml:<line>:"), with `parts`.
void expect_error_at(const std::string& text, int line, std::initializer_list<const char*> parts) {
  expect_error(text, parts);
  const std::string where = "edited.yaml:" + std::to_string(line) + ":";
  const std::string msg = error_of(text);
  EXPECT_EQ(msg.rfind(where, 0), 0u) << "not at " << where << ": " << msg;
}

// "(line N)": where the first of two boards owning one thing is.
std::string first_at(int line) { return "(line " + std::to_string(line) + ")"; }

TEST(TopologyErrors, TorqueBoardOutsideTheSetpointWords) {
  expect_error(edited("{address: 3, joint: torso_yaw}", "{address: 5, joint: torso_yaw}"),
               {"buses[0].boards[2].address", "found '5'", "1-4 for a joint board"});
}

TEST(TopologyErrors, AddressOutOfRange) {
  expect_error(edited("{address: 14, inertial: imu", "{address: 15, inertial: imu"),
               {"buses[8].boards[0].address", "1-14"});
  expect_error(edited("{address: 14, inertial: imu", "{address: 0, inertial: imu"),
               {"buses[8].boards[0].address", "an integer in [1, 1000]"});
}

TEST(TopologyErrors, UnknownJointAndSensor) {
  expect_error(edited("joint: l_elbow}", "joint: l_wrist}"),
               {"buses[1].boards[3].joint", "unknown joint 'l_wrist'", "one of torso_pitch"});
  expect_error(
      edited("strain: r_foot_ft,", "strain: r_leg_ft,"),
      {"buses[7].boards[1].strain", "unknown sensor 'r_leg_ft'", "l_foot_ft or r_foot_ft"});
}

TEST(TopologyErrors, JointOnNoBoard) {
  expect_error(edited("      - {address: 4, joint: r_elbow}\n", ""),
               {"buses:", "no board for r_elbow", "every one of the 23 controlled joints"});
}

// A joint twice on one bus used to name the bus from one not yet added (a crash); both places
// are named, the first with its line.
TEST(TopologyErrors, JointTwiceOnOneBus) {
  const std::string from = "{address: 2, joint: torso_roll}";
  const std::string first = first_at(default_line("{address: 1, joint: torso_pitch}"));
  expect_error_at(
      edited(from, "{address: 2, joint: torso_pitch}"), default_line(from),
      {"buses[0].boards[1].joint", "found joint 'torso_pitch' already on bus 'torso' address 1",
       first.c_str(), "expected each joint on exactly one board"});
}

TEST(TopologyErrors, JointTwiceOnTwoBuses) {
  const std::string from = "{address: 3, joint: r_shoulder_yaw}";
  const std::string first = first_at(default_line("{address: 3, joint: l_shoulder_yaw}"));
  expect_error_at(edited(from, "{address: 3, joint: l_shoulder_yaw}"), default_line(from),
                  {"buses[2].boards[2].joint",
                   "found joint 'l_shoulder_yaw' already on bus 'left_arm' address 3",
                   first.c_str(), "expected each joint on exactly one board"});
}

// The same address twice on a bus, whatever the boards own.
TEST(TopologyErrors, AddressTwiceOnABus) {
  const std::string from = "{address: 3, joint: torso_yaw}";
  expect_error_at(
      edited(from, "{address: 1, joint: torso_yaw}"), default_line(from),
      {"buses[0].boards[2].address", "found address 1 already used by torso_pitch on bus 'torso'",
       "expected a free address on this bus"});
  expect_error_at(
      edited("accelerometer_hz: 1000}\n",
             "accelerometer_hz: 1000}\n      - {address: 14, strain: r_foot_ft}\n"),
      default_line("accelerometer_hz: 1000}") + 1,
      {"buses[8].boards[1].address", "found address 14 already used by imu on bus 'imu'",
       "expected a free address on this bus"});
}

TEST(TopologyErrors, SensorTwiceOrMissing) {
  std::string from = "strain: r_foot_ft,";
  std::string first = first_at(default_line("strain: l_foot_ft,"));
  expect_error_at(
      edited(from, "strain: l_foot_ft,"), default_line(from),
      {"buses[7].boards[1].strain", "found sensor 'l_foot_ft' already on bus 'feet_ft' address 13",
       first.c_str(), "expected each sensor on exactly one board"});
  // The IMU also on the right arm's bus, read first: the imu bus's own board is refused.
  from = "      - {address: 4, joint: r_elbow}\n";
  first = first_at(default_line(from) + 1);
  expect_error_at(
      edited(from, from + "      - {address: 9, inertial: imu}\n"),
      default_line("{address: 14, inertial: imu") + 1,
      {"buses[8].boards[0].inertial", "found sensor 'imu' already on bus 'right_arm' address 9",
       first.c_str(), "expected each sensor on exactly one board"});
  expect_error(edited("  - name: imu\n    interface: can8\n    bitrate_bps: 1000000\n    boards:\n"
                      "      - {address: 14, inertial: imu, quaternion_hz: 1000, gyro_hz: 1000, "
                      "accelerometer_hz: 1000}\n",
                      ""),
               {"buses:", "no board for imu", "boards for l_foot_ft, r_foot_ft (strain) and imu"});
}

TEST(TopologyErrors, RatesBitratesAndKeys) {
  expect_error(edited("feedback_hz: 1000", "feedback_hz: 2000"),
               {"joint_defaults.feedback_hz", "found '2000'", "at most the control rate"});
  // A rate left to the defaults fits the control rate too.
  std::string slow = edited("joint_defaults:\n  feedback_hz: 1000\n", "joint_defaults:\n");
  slow.replace(slow.find("control_rate_hz: 1000"), 21, "control_rate_hz: 500");
  expect_error(slow, {"buses[0].boards[0].feedback_hz", "found nothing (the default 1000 Hz)",
                      "expected a rate in (0, 500] Hz (at most the control rate)"});
  expect_error(edited("rate_hz: 1000, force", "rate_hz: -1, force"),
               {"buses[7].boards[0].rate_hz", "a number in (0, 1000000] Hz"});
  expect_error(
      edited("bitrate_bps: 1000000\n    boards:\n      - {address: 1, joint: torso_pitch}",
             "bitrate_bps: 2000000\n    boards:\n      - {address: 1, joint: torso_pitch}"),
      {"buses[0].bitrate_bps", "a number in [10000, 1000000] bit/s"});
  // The interface runs at a whole bit rate: a fraction would be truncated on the way to it.
  expect_error(
      edited("bitrate_bps: 1000000\n    boards:\n      - {address: 1, joint: torso_pitch}",
             "bitrate_bps: 500000.5\n    boards:\n      - {address: 1, joint: torso_pitch}"),
      {"buses[0].bitrate_bps", "found '500000.5', expected a whole number of bit/s"});
  expect_error(edited("interface: can1", "interface: can1\n    bitrate: 500000"),
               {"buses[1].bitrate", "unknown key 'bitrate'", "bitrate_bps"});
  // A bus name or interface twice: refused at the second, naming the field.
  expect_error_at(edited("interface: can2", "interface: can1"), default_line("interface: can2"),
                  {"buses[2].interface", "found 'can1' again", "an interface no other bus uses"});
  expect_error_at(edited("name: right_arm", "name: left_arm"), default_line("name: right_arm"),
                  {"buses[2].name", "found 'left_arm' again", "a name no other bus has"});
  expect_error(edited("{address: 1, joint: torso_pitch}",
                      "{address: 1, joint: torso_pitch, strain: l_foot_ft}"),
               {"buses[0].boards[0]", "exactly one of joint"});
}

// The torso bus's interface replaced by `yaml` (a YAML scalar) is refused at its line, naming the
// field, what breaks the rule and the rule.
void expect_bad_interface(const std::string& yaml, const char* found) {
  SCOPED_TRACE(yaml);
  expect_error_at(
      edited("interface: can0", "interface: " + yaml), default_line("interface: can0"),
      {"buses[0].interface: found ", found,
       "expected a Linux interface name: 1-15 characters (IFNAMSIZ - 1), no whitespace, "
       "'/', ':' or control characters, not '.' or '..', not starting with '-'"});
}

TEST(TopologyErrors, InterfaceNames) {
  expect_bad_interface("\"\"", "'' (an empty name)");
  expect_bad_interface("can0123456789abc", "'can0123456789abc' (16 characters)");
  expect_bad_interface("\"can 0\"", "'can 0' (a space at character 4)");
  expect_bad_interface("\"can\\n0\"", "'can\\n0' (a newline at character 4)");
  expect_bad_interface("\"can\\t0\"", "'can\\t0' (whitespace at character 4)");
  expect_bad_interface("can/0", "'can/0' ('/' at character 4)");
  expect_bad_interface("\"can:0\"", "'can:0' (':' at character 4)");
  expect_bad_interface("\".\"", "'.' ('.')");
  expect_bad_interface("\"..\"", "'..' ('..')");
  expect_bad_interface("\"-can0\"", "'-can0' (a leading '-')");
  expect_bad_interface("\"can\\x01\"", "'can\\x01' (a control character at character 4)");
  expect_bad_interface("\"can\\x7f\"", "'can\\x7f' (a control character at character 4)");
  expect_bad_interface("\"can\\0\"", "'can\\x00' (a control character at character 4)");
}

TEST(Topology, InterfaceNamesTheRulesAllow) {
  for (const char* name : {"c", "can0123456789ab", "vcan-0", "can_0", "can.0", "..can", "can0-"}) {
    const std::string msg = error_of(edited("interface: can0", std::string("interface: ") + name));
    EXPECT_EQ(msg, "") << name;
  }
  // A shared-memory bus's interface is a segment name, not a network interface (the SIL's are
  // "<session>-<bus>", longer than 15 characters).
  EXPECT_EQ(error_of(edited("interface: can0",
                            "interface: sil-12345-left_knee_ankle\n    transport: shared_memory")),
            "");
}

// Every topology the project ships loads, and the built-in one is the shipped default file.
TEST(Topology, ShippedTopologiesLoad) {
  const std::filesystem::path dir =
      std::filesystem::path(ICUB_SOURCE_DIR) / "firmware_if/topologies";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    EXPECT_NO_THROW(load_topology(entry.path().string())) << entry.path();
  }
  EXPECT_GE(files, 1);
  const std::string text = yaml::read_text_file((dir / "icub_1khz.yaml").string(), "topology");
  EXPECT_EQ(text, default_topology_yaml());
}

TEST(TopologyErrors, FileAndSyntax) {
  try {
    load_topology("/nonexistent/topology.yaml");
    FAIL() << "a missing file loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("/nonexistent/topology.yaml: cannot open the CAN topology file"),
        std::string::npos)
        << e.what();
  }
  expect_error("buses: [\n", {"YAML syntax error"});
  expect_error("control_rate_hz: 1000\n", {"buses", "a list of at least one bus"});
  // A file on disk loads like the built-in text.
  const std::string path = ::testing::TempDir() + "topology_copy.yaml";
  std::ofstream(path) << default_topology_yaml();
  EXPECT_EQ(load_topology(path).buses.size(), 9u);
}

}  // namespace
}  // namespace icub::firmware_if
