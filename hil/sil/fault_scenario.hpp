// Fault scenarios (docs/FAULTS.md): one YAML file per fault of the fault matrix
// (hil/experiments/faults/*.yaml): what goes wrong, where, when, with which parameters, and what
// the controller is expected to do. The fault-matrix test and command apply them to the lockstep
// SIL (the simulator's virtual boards, the fault-injecting transports, the robot interface, the
// controller). Configure time: parsing and validation allocate and throw std::runtime_error with
// "<file>:<line>:<col>: <field>: found <what>, expected <what>" (firmware_if/yaml_reader.hpp).
//
//   name: loss_1pct                       # the file's stem
//   description: ...                      # optional
//   fault: frame_loss                     # FaultKind, by its name below
//   where: {bus: all, direction: both}    # what the kind needs (see FaultTarget)
//   when: {from: push, start_s: -1.0, duration_s: 4.0}   # or duration_cycles; none: to the end
//   parameters: {probability: 0.01, seed: 7}             # the kind's (see FaultParameters)
//   expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.012}
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "firmware_if/topology.hpp"

namespace icub::hil {

// The faults of the fault matrix (docs/FAULTS.md), by their YAML names.
enum class FaultKind : std::uint8_t {
  kFrameLoss,          // frame_loss: each frame lost with `probability`
  kLossBurst,          // loss_burst: every frame lost for burst_cycles every burst_period_cycles
  kLateFrames,         // late_frames: frames delay_cycles late
  kDuplicatedFrames,   // duplicated_frames: each frame twice with `probability`
  kCorruptPayload,     // corrupt_payload: one payload bit flipped with `probability`
  kWrongDlc,           // wrong_dlc: another DLC with `probability`
  kSilentJointBoard,   // silent_joint_board: the joint's board neither sends nor drives
  kBoardReset,         // board_reset: the joint's board power-cycled (idle, no broadcast policy)
  kOverCurrent,        // overcurrent: the joint's board raises OverCurrent (hwFault, motor off)
  kEncoderJump,        // encoder_jump: the reported position offset by offset_rad
  kEncoderOutOfRange,  // encoder_out_of_range: the position reported beyond_limit_rad past a limit
  kFtSpike,            // ft_spike: force_N / torque_Nm on top of `frames` F/T frames
  kFtLoss,             // ft_loss: the strain board silent
  kImuLoss,            // imu_loss: the inertial board silent
  kBusOff,             // bus_off: the node (the host's by default) off the bus
  kBabblingNode,       // babbling_node: a node floods the bus with identifier `id`
  kControllerOverrun,  // controller_overrun: the controller's tick late by overrun_cycles
};
inline constexpr int kNumFaultKinds = 17;
const char* fault_kind_name(FaultKind kind) noexcept;

// The documented reactions (docs/FAULTS.md).
enum class FaultReaction : std::uint8_t { kRideThrough, kDegrade, kSafeStop };
const char* fault_reaction_name(FaultReaction reaction) noexcept;

// Which way the frames a frame fault acts on travel.
enum class FrameDirection : std::uint8_t { kToHost, kToBoards, kBoth };

// Where. Each kind uses some fields; the others stay at their defaults (the file may not set
// them: an unused key is an error).
struct FaultTarget {
  // Frame faults, bus_off, babbling_node: a bus of the topology; frame faults also take "all".
  std::string bus;
  int bus_index = -1;                                // in Topology::buses; -1: all
  FrameDirection direction = FrameDirection::kBoth;  // frame faults
  // Frame faults: only frames with (id & id_mask) == id_match (default: all).
  std::uint16_t id_mask = 0;
  std::uint16_t id_match = 0;
  // Board and encoder faults: the joint whose board it is (model::kJointNames).
  std::string joint;
  int joint_index = -1;
  // ft_spike, ft_loss (l_foot_ft, r_foot_ft), imu_loss (imu).
  std::string sensor;
  firmware_if::Sensor sensor_id = firmware_if::Sensor::kImu;
  // bus_off: "host" or the name of a board on that bus.
  std::string node = "host";
};

// When, in simulated time: from the start of the run or from the push's start (the experiment's
// push on one foot); start_s may be negative with from push (before it).
enum class FaultClock : std::uint8_t { kRun, kPush };
struct FaultWhen {
  FaultClock from = FaultClock::kPush;
  double start_s = 0.0;
  double duration_s = -1.0;  // < 0: to the end of the run
  int duration_cycles = -1;  // >= 1 when given in cycles (then duration_s = cycles x period)
};

// The kind's parameters (defaults where a kind has one; required ones are checked per kind).
struct FaultParameters {
  double probability = 0.0;       // frame_loss, duplicated_frames, corrupt_payload, wrong_dlc
  int burst_cycles = 0;           // loss_burst
  int burst_period_cycles = 0;    // loss_burst: a burst starts every this many cycles
  int delay_cycles = 0;           // late_frames
  std::uint64_t seed = 1;         // the random frame faults
  double offset_rad = 0.0;        // encoder_jump
  double beyond_limit_rad = 0.0;  // encoder_out_of_range: past the upper limit (> 0)
  std::array<double, 3> force_N{}, torque_Nm{};  // ft_spike, sensor frame
  int frames = 1;                                // ft_spike
  std::uint16_t id = 0x000;                      // babbling_node
  int frames_per_cycle = 16;                     // babbling_node
  int overrun_cycles = 1;                        // controller_overrun
};

struct FaultExpectation {
  FaultReaction reaction = FaultReaction::kRideThrough;
  bool recovers = false;  // the push experiment must still recover under the fault
  // The documented detection bound, s (docs/FAULTS.md, for the default topology); < 0: nothing
  // to detect (the fault is ridden through without a flag, e.g. 1% loss).
  double detection_bound_s = -1.0;
};

struct FaultScenario {
  std::string source;  // the file (for messages)
  std::string name;
  std::string description;
  FaultKind kind = FaultKind::kFrameLoss;
  FaultTarget where;
  FaultWhen when;
  FaultParameters parameters;
  FaultExpectation expect;
};

// Reads and validates a fault scenario file against a topology (bus, joint and sensor names).
FaultScenario load_fault_scenario(const std::string& path, const firmware_if::Topology& topology =
                                                               firmware_if::default_topology());
// The same from text; `source` names it in messages.
FaultScenario parse_fault_scenario(
    const std::string& yaml_text, const std::string& source,
    const firmware_if::Topology& topology = firmware_if::default_topology());

}  // namespace icub::hil
