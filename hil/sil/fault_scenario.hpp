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
//   also:                                 # optional: more faults in the same run, each as above
//     - {fault: imu_loss, when: {from: trigger, start_s: 0.1}, detection_bound_s: 0.012}
//   expect: {reaction: ride_through, recovers: true, detection_bound_s: 0.012,
//            outcome: standing, judge_after_s: 5}
//
// expect.outcome (FaultOutcome) is what the design says the row ends in, judged judge_after_s
// (default 5 s) after the latest of the faults' onsets, the safe stop and the push's end
// (hil/experiments/fault_matrix.hpp). A scenario holds at most one frame fault (the host's fault
// decorator on a bus takes one set of frame faults).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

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

// When, in simulated time: from the start of the run, the push's start (the experiment's push on
// one foot), the step's trigger (the first period after the controller chose to step) or its
// touchdown (the first period after the controller took it); start_s may be negative except from
// the run. The matrix takes the events from a run with the scenario's faults that start on an
// earlier clock (run < push < trigger < touchdown), so the same run up to the event.
enum class FaultClock : std::uint8_t { kRun, kPush, kTrigger, kTouchdown };
const char* fault_clock_name(FaultClock clock) noexcept;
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

// How the row is to end (docs/FAULTS.md, the matrix): standing (the robot on its feet at the
// judgement), crane (a fall is expected: the fault leaves a leg or the torso unpowered, the robot
// needs the crane), not_capturable (the true ICP lies outside every support the controller can
// still reach: a fall is no failure of the controller's).
enum class FaultOutcome : std::uint8_t { kStanding, kCrane, kNotCapturable };
const char* fault_outcome_name(FaultOutcome outcome) noexcept;

struct FaultExpectation {
  FaultReaction reaction = FaultReaction::kRideThrough;
  bool recovers = false;  // the push experiment must still recover under the fault
  // The documented detection bound, s (docs/FAULTS.md, for the default topology); < 0: nothing
  // to detect (the fault is ridden through without a flag, e.g. 1% loss).
  double detection_bound_s = -1.0;
  FaultOutcome outcome = FaultOutcome::kStanding;
  double judge_after_s = 5.0;  // the judgement, after the latest onset, safe stop or push end
};

// One more fault of a scenario (FaultScenario::also).
struct FaultSpec {
  FaultKind kind = FaultKind::kFrameLoss;
  FaultTarget where;
  FaultWhen when;
  FaultParameters parameters;
  double detection_bound_s = -1.0;  // as FaultExpectation's, for this fault
};

struct FaultScenario {
  std::string source;  // the file (for messages)
  std::string name;
  std::string description;
  FaultKind kind = FaultKind::kFrameLoss;  // the first fault
  FaultTarget where;
  FaultWhen when;
  FaultParameters parameters;
  std::vector<FaultSpec> also;  // the others, in the file's order
  FaultExpectation expect;
};

// The scenario's faults: 1 + also.size(); fault k as a single-fault scenario (k = 0 the first,
// with expect's detection bound; k >= 1 also[k - 1], with its own), for one FaultInjector each.
std::size_t fault_count(const FaultScenario& s) noexcept;
FaultScenario single_fault(const FaultScenario& s, std::size_t k);
// Frame loss, bursts, late, duplicated, corrupt frames, wrong DLCs.
bool is_frame_fault_kind(FaultKind kind) noexcept;

// Reads and validates a fault scenario file against a topology (bus, joint and sensor names).
FaultScenario load_fault_scenario(const std::string& path, const firmware_if::Topology& topology =
                                                               firmware_if::default_topology());
// The same from text; `source` names it in messages.
FaultScenario parse_fault_scenario(
    const std::string& yaml_text, const std::string& source,
    const firmware_if::Topology& topology = firmware_if::default_topology());

}  // namespace icub::hil
