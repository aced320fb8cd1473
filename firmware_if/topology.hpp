// The CAN topology: buses, the boards on each (address, what they own), their rates, and the
// host's detection thresholds (firmware_if/topologies/*.yaml; docs/results.md, CAN buses).
// Configure-time: parsing and validation allocate and throw std::runtime_error with
// "<file>:<line>:<col>: <field>: found <what>, expected <what>"; what the tick uses is the flat,
// validated result.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "model/model.hpp"

namespace icub::firmware_if {

enum class BoardKind : std::uint8_t { kJoint, kStrain, kInertial };
const char* board_kind_name(BoardKind kind) noexcept;

// The sensors a strain or inertial board can own.
enum class Sensor : std::uint8_t { kLeftFootFt, kRightFootFt, kImu };
inline constexpr int kNumSensors = 3;
inline constexpr std::array<const char*, kNumSensors> kSensorNames = {"l_foot_ft", "r_foot_ft",
                                                                      "imu"};

struct JointBoardConfig {
  int joint = -1;                         // index in model::kJointNames
  double feedback_hz = 1000.0;            // type 0 frames
  double status_hz = 10.0;                // periodic STATUS
  double status_sporadic_max_hz = 100.0;  // STATUS at once on a change, at most this often
  double watchdog_s = 0.02;               // setpoint watchdog: no setpoint this long -> safe state
};

struct StrainBoardConfig {
  Sensor sensor = Sensor::kLeftFootFt;
  double rate_hz = 1000.0;  // force and torque frames each
  double force_full_scale_N = 1000.0;
  double torque_full_scale_Nm = 40.0;
};

struct InertialBoardConfig {
  double quaternion_hz = 1000.0;
  double gyro_hz = 1000.0;
  double accelerometer_hz = 1000.0;
};

struct BoardConfig {
  std::uint8_t address = 0;  // 1..14 (joint boards in torque mode: 1..4)
  BoardKind kind = BoardKind::kJoint;
  std::string name;              // the joint's or the sensor's name
  JointBoardConfig joint;        // kind == kJoint
  StrainBoardConfig strain;      // kind == kStrain
  InertialBoardConfig inertial;  // kind == kInertial
};

// How the host reaches a bus: a SocketCAN interface (the robot's can0.., or vcan0.. in SIL), or
// the user-space virtual bus in POSIX shared memory (firmware_if/shared_bus.hpp), whose segment
// "/<interface>" the other side (the simulated boards) owns.
enum class BusTransport { kSocketCan, kSharedMemory };
const char* bus_transport_name(BusTransport t) noexcept;

struct BusConfig {
  std::string name;
  std::string interface;  // SocketCAN interface (Linux name rules, checked) or shared segment name
  BusTransport transport = BusTransport::kSocketCan;
  double bitrate_bps = 1e6;  // classical CAN: up to 1 Mbit/s
  double load_limit = 0.8;   // worst-case load above this is refused (fraction of the bitrate)
  double polling_hz = 20.0;  // budget for polling request + reply pairs per second
  std::vector<BoardConfig> boards;
};

// Where a joint lives.
struct JointSlot {
  int bus = -1;    // index in Topology::buses
  int board = -1;  // index in that bus's boards
  std::uint8_t address = 0;
};

struct SensorSlot {
  int bus = -1;
  int board = -1;
  std::uint8_t address = 0;
};

struct Topology {
  std::string source;  // the file it came from (for messages)
  double control_rate_hz = 1000.0;
  // Host-side detection: a joint board is silent after this many control periods without
  // feedback; an F/T or IMU is stale after this many periods without a new frame.
  int silent_after_periods = 10;
  int stale_after_periods = 10;
  std::vector<BusConfig> buses;
  std::array<JointSlot, model::kNumJoints> joints{};
  std::array<SensorSlot, kNumSensors> sensors{};
};

// Reads and validates a topology file.
Topology load_topology(const std::string& path);
// The same from text; `source` names it in messages.
Topology parse_topology(const std::string& yaml_text, const std::string& source);

// The default 1 kHz topology for the iCub's 23 joints, two foot F/T sensors and the IMU
// (firmware_if/topologies/icub_1khz.yaml, compiled in).
const char* default_topology_yaml() noexcept;
const char* default_topology_source() noexcept;
Topology default_topology();

}  // namespace icub::firmware_if
