// The host's side of the CAN buses (ros2_control's hardware-interface role): frames in, the
// controller's typed SensorState out; its Command in, setpoint frames out; the start-up and
// shut-down sequences that bring the boards into torque control and back to a safe state.
//
//   configure: RobotInterface(topology, one transport per bus)      (allocates)
//   start-up:  startup_step(now) each period until kDone or kFailed  (noexcept, no heap)
//   run:       read(now, sensors); ... controller ...; write(command) (noexcept, no heap)
//   shut-down: shutdown_step(now, supported) each period until kDone
//
// read() marks a joint invalid when its board is silent (no feedback for silent_after_periods
// plus one feedback interval) or reports a fault word; its mode is reported in health(), not
// folded in (during start-up and shut-down the boards are rightly not in torque mode). An F/T
// is invalid when either frame is stale (stale_after_periods) or saturated, the IMU when any of
// its streams is stale. Frames from addresses the topology does not have on a bus
// are counted, as are frames the decoder rejects. The controller's I/O types
// (control/sensor_state.hpp, control/command.hpp) are plain data; firmware_if includes them and
// nothing else of control/ (docs/ARCHITECTURE.md).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "control/command.hpp"
#include "control/sensor_state.hpp"
#include "firmware_if/protocol.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/transport.hpp"

namespace icub::firmware_if {

enum class SequenceStatus : std::uint8_t { kPending, kDone, kFailed };

struct StartupConfig {
  double reply_timeout_s = 0.02;   // per request
  int attempts = 3;                // requests per stage before the sequence fails
  double streams_timeout_s = 0.1;  // after CONTROLLER_RUN: every board's periodic frames seen
};

// What the host knows of one board (diagnostics; the tick reads it, never allocates).
struct BoardHealth {
  bool seen = false;           // any frame from it since configure
  double last_frame_s = -1.0;  // time of the last frame (read()'s now), s
  bool firmware_ok = false;    // answered GET_FIRMWARE_VERSION with a compatible protocol
  FirmwareVersion firmware;
  ControlMode mode = ControlMode::kIdle;  // from STATUS or GET_CONTROL_MODE
  std::uint32_t fault_word = 0;           // the last STATUS's
  bool silent = false;                    // a joint board past silent_after_periods
};

struct BusCounters {
  DecodeCounters decode;              // by status
  std::uint64_t unknown_source = 0;   // decoded, but from an address the topology lacks here
  std::uint64_t unexpected = 0;       // decoded, known source, a message the host does not take
  std::uint64_t setpoint_frames = 0;  // sent by write()
  std::uint64_t send_failures = 0;    // frames the transport did not queue
};

class RobotInterface {
 public:
  // buses[i] carries topology.buses[i]; the transports must outlive the interface. Throws
  // std::invalid_argument when the counts differ or a transport is null.
  RobotInterface(const Topology& topology, std::span<CanTransport* const> buses,
                 const StartupConfig& startup = {});

  // Start-up: firmware versions (every board), broadcast policies, torque mode (joint boards,
  // verified), PWM on and CONTROLLER_RUN, then every periodic stream seen. Call once per period
  // with the time; on kFailed, startup_error() names the bus, address, board and step.
  SequenceStatus startup_step(double now_s) noexcept;
  // Shut-down: position control on every joint board (the boards hold position: the safe
  // state, verified), then, once `supported` (the robot on the crane or on the ground at rest),
  // CONTROLLER_IDLE and PWM off.
  SequenceStatus shutdown_step(double now_s, bool supported) noexcept;
  const char* startup_error() const noexcept { return error_.data(); }

  // Drains every bus and fills sensors (time_s = now_s). Values keep their last good reading.
  void read(double now_s, control::SensorState& sensors) noexcept;
  // One setpoint frame per bus with joint boards, each torque clamped to its joint's limit.
  void write(const control::Command& command) noexcept;

  const Topology& topology() const noexcept { return topology_; }
  const BoardHealth& health(int bus, int board) const noexcept;
  const BusCounters& counters(int bus) const noexcept;
  // Joints whose setpoint was clamped or not finite in the last write() (bit j: joint j).
  std::uint32_t saturated_joints() const noexcept { return saturated_; }

 private:
  struct Board {
    int bus = 0;
    int index = 0;  // in the bus's boards
    const BoardConfig* config = nullptr;
    BoardHealth health;
    // Latest values (SI) and when they arrived.
    double position_rad = 0.0, velocity_radps = 0.0, torque_Nm = 0.0;
    double feedback_s = -1.0;
    std::array<double, 3> force_N{}, torque_ft_Nm{};
    double force_s = -1.0, torque_ft_s = -1.0;
    bool ft_saturated = false;
    std::array<double, 4> quaternion_wxyz{1.0, 0.0, 0.0, 0.0};
    std::array<double, 3> gyro_radps{}, accel_mps2{};
    double quaternion_s = -1.0, gyro_s = -1.0, accel_s = -1.0;
    bool replied = false;  // to the current sequence stage's request
  };
  struct Sequence {
    int stage = 0;
    int attempt = 0;
    double sent_s = -1.0;
    double stage_start_s = -1.0;
    SequenceStatus status = SequenceStatus::kPending;
  };
  static bool active(const Sequence& s) noexcept {
    return s.stage_start_s >= 0.0 && s.status == SequenceStatus::kPending;
  }

  void drain(double now_s) noexcept;
  void take(int bus, const Message& m, double now_s) noexcept;
  Board* board_at(int bus, std::uint8_t address) noexcept;
  void send(int bus, const CanFrame& frame) noexcept;
  // Sends the stage's request to every board it concerns that has not replied; true when all
  // replied; fails the sequence after the last attempt.
  bool request_stage(Sequence& seq, double now_s, const char* what, bool joint_boards_only,
                     CanFrame (*make)(const Board&)) noexcept;
  void fail(Sequence& seq, const Board& b, const char* what) noexcept;
  // The common entry of both sequences: drains the buses; false once the sequence has ended.
  bool enter_step(Sequence& seq, double now_s) noexcept;
  void next_stage(Sequence& seq, double now_s) noexcept;

  Topology topology_;
  std::vector<CanTransport*> buses_;
  StartupConfig startup_;
  std::vector<Board> boards_;     // all buses, in topology order
  std::vector<int> first_board_;  // per bus: index of its first board in boards_
  std::array<int, model::kNumJoints> joint_board_{};  // index in boards_
  std::array<int, kNumSensors> sensor_board_{};
  std::vector<BusCounters> counters_;
  struct SetpointWords {                       // per bus, fixed at configure time
    std::array<int, 4> joint{-1, -1, -1, -1};  // the joint of word w (board address w + 1)
    std::array<double, 4> limit_Nm{};          // its torque limit (0: no board)
    bool any = false;
  };
  std::vector<SetpointWords> setpoint_words_;
  std::array<CanFrame, 64> rx_{};
  Sequence startup_seq_, shutdown_seq_;
  std::array<char, 256> error_{};
  std::uint32_t saturated_ = 0;
  double period_s_ = 0.001;
};

}  // namespace icub::firmware_if
