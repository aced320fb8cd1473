// firmware_if/topology.hpp: the default topology maps every joint and sensor once; each
// validation rule refuses a broken file with a message naming the file, the field and what was
// expected.
#include "firmware_if/topology.hpp"

#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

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

TEST(TopologyErrors, DuplicateAddressOnABus) {
  expect_error(
      edited("{address: 2, joint: torso_roll}", "{address: 1, joint: torso_roll}"),
      {"buses[0].boards[1].address", "address 1 already used by torso_pitch", "a free address"});
}

TEST(TopologyErrors, TorqueBoardOutsideTheSetpointWords) {
  expect_error(edited("{address: 3, joint: torso_yaw}", "{address: 5, joint: torso_yaw}"),
               {"buses[0].boards[2].address", "found '5'", "1-4 for a joint board"});
}

TEST(TopologyErrors, AddressOutOfRange) {
  expect_error(edited("{address: 14, inertial: imu", "{address: 15, inertial: imu"),
               {"buses[8].boards[0].address", "1-14"});
  expect_error(edited("{address: 14, inertial: imu", "{address: 0, inertial: imu"),
               {"buses[8].boards[0].address", "an integer >= 1"});
}

TEST(TopologyErrors, UnknownJointAndSensor) {
  expect_error(edited("joint: l_elbow}", "joint: l_wrist}"),
               {"buses[1].boards[3].joint", "unknown joint 'l_wrist'", "one of torso_pitch"});
  expect_error(
      edited("strain: r_foot_ft,", "strain: r_leg_ft,"),
      {"buses[7].boards[1].strain", "unknown sensor 'r_leg_ft'", "l_foot_ft or r_foot_ft"});
}

TEST(TopologyErrors, JointMappedTwiceOrNotAtAll) {
  expect_error(edited("{address: 3, joint: r_shoulder_yaw}", "{address: 3, joint: l_shoulder_yaw}"),
               {"buses[2].boards[2].joint", "'l_shoulder_yaw' already on bus 'left_arm' address 3",
                "each joint on exactly one board"});
  expect_error(edited("      - {address: 4, joint: r_elbow}\n", ""),
               {"buses:", "no board for r_elbow", "every one of the 23 controlled joints"});
}

TEST(TopologyErrors, SensorTwiceOrMissing) {
  expect_error(edited("strain: r_foot_ft,", "strain: l_foot_ft,"),
               {"buses[7].boards[1]", "sensor 'l_foot_ft' again"});
  expect_error(edited("  - name: imu\n    interface: can8\n    bitrate_bps: 1000000\n    boards:\n"
                      "      - {address: 14, inertial: imu, quaternion_hz: 1000, gyro_hz: 1000, "
                      "accelerometer_hz: 1000}\n",
                      ""),
               {"buses:", "no board for imu", "boards for l_foot_ft, r_foot_ft (strain) and imu"});
}

TEST(TopologyErrors, RatesBitratesAndKeys) {
  expect_error(edited("feedback_hz: 1000", "feedback_hz: 2000"),
               {"joint_defaults.feedback_hz", "found '2000'", "at most the control rate"});
  expect_error(edited("rate_hz: 1000, force", "rate_hz: -1, force"),
               {"buses[7].boards[0].rate_hz", "a number > 0"});
  expect_error(
      edited("bitrate_bps: 1000000\n    boards:\n      - {address: 1, joint: torso_pitch}",
             "bitrate_bps: 2000000\n    boards:\n      - {address: 1, joint: torso_pitch}"),
      {"buses[0].bitrate_bps", "at most 1000000"});
  expect_error(edited("interface: can1", "interface: can1\n    bitrate: 500000"),
               {"buses[1].bitrate", "unknown key 'bitrate'", "bitrate_bps"});
  expect_error(edited("interface: can2", "interface: can1"),
               {"buses[2].interface", "'can1' again", "an interface no other bus uses"});
  expect_error(edited("name: right_arm", "name: left_arm"), {"buses[2].name", "'left_arm' again"});
  expect_error(edited("{address: 1, joint: torso_pitch}",
                      "{address: 1, joint: torso_pitch, strain: l_foot_ft}"),
               {"buses[0].boards[0]", "exactly one of joint"});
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
