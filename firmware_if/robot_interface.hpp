// The host's side of the CAN buses (ros2_control's hardware-interface role): frames in, the
// controller's typed SensorState out; its Command in, setpoint frames out; the start-up and
// shut-down sequences that bring the boards into torque control and back to a safe state.
//
//   configure: RobotInterface(topology, one transport per bus)      (allocates)
//   start-up:  startup_step(now) each period until kDone or kFailed  (noexcept, no heap)
//   run:       read(now, sensors); ... controller ...; write(command) (noexcept, no heap)
//   shut-down: shutdown_step(now, supported) each period until kDone
// The crane start-up (docs/design.md, start-up) starts the joint boards in position mode instead
// (StartupConfig::joint_mode); the host then moves them (move_to), calibrates the F/T offsets
// (set_ft_offsets) and switches them to torque (torque_switch_step) after its first setpoints.
//
// Every frame is taken at its receive time (the transport's stamp, CanTransport::
// receive_clock_ns(); the read's time when the transport has none): ages and gaps run from when
// frames arrived, not from when they were read, and a frame that waited longer than
// PlausibilityConfig::backlog_after_periods (the host did not read) is counted.
//
// A board is silent once a gap in one of its streams (joint feedback, either F/T frame, any IMU
// stream) exceeds its allowance: silent_after_periods (joints) or stale_after_periods (F/T, IMU)
// plus one frame interval plus half a period of arrival jitter, between two frames or from the
// last frame to a read. Silence is latched (BoardHealth::silent, BusCounters::silences): frames
// that come later, late ones included, do not make the board valid again until a new interface
// is configured. read() marks a joint invalid when its board is silent (or has sent no feedback
// yet), reports a fault word, its bus is off (the host cannot send its setpoints) or its last
// feedback frame was implausible (PlausibilityConfig: a position outside the joint's limits plus
// a margin, a speed or a position change since the last good frame beyond the maximum joint
// speed); its mode is reported in health(), not folded in (during start-up and shut-down the
// boards are rightly not in torque mode). An F/T is invalid when its board is silent, either
// frame's last good value is stale (stale_after_periods plus one interval), saturated, at full
// scale or implausible (a change since the last good frame beyond PlausibilityConfig's step), the
// IMU when its board is silent. An implausible frame is counted and dropped: the value is the
// last good one, and its age (the SourceStatus's) grows from the last good frame's receive time.
// docs/FAULTS.md has the whole table. Frames from
// addresses the topology does not have on a bus are counted, as are frames the decoder rejects. The
// controller's I/O types (control/sensor_state.hpp, control/command.hpp) are plain data;
// firmware_if includes them and nothing else of control/ (docs/decisions.md).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "control/command.hpp"
#include "control/config_fields.hpp"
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
  // The joint boards' mode when the start-up is done: torque (the controller takes over at once)
  // or position (the crane start-up: the boards hold, then move_to() and torque_switch_step()).
  ControlMode joint_mode = ControlMode::kTorque;
  // The lowest protocol minor version every board must speak (POSITION_MOVE needs 1.1).
  int min_protocol_minor = 0;
};

template <class V>
void visit(V& v, StartupConfig& c) {
  using namespace config;
  v.number("reply_timeout_s", c.reply_timeout_s, "s, per request", positive());
  v.integer("attempts", c.attempts, "requests per stage before the sequence fails", at_least(1));
  v.number("streams_timeout_s", c.streams_timeout_s,
           "s, after CONTROLLER_RUN every board's periodic frames must be seen", positive());
  v.choice("joint_mode", c.joint_mode,
           {{"torque", ControlMode::kTorque}, {"position", ControlMode::kPosition}},
           "the joint boards' mode when the start-up is done (the crane start-up: position)");
  v.integer("min_protocol_minor", c.min_protocol_minor,
            "the lowest protocol minor version every board must speak (the crane start-up: 1)",
            at_least(0, 255));
}

// Offsets subtracted from a foot F/T's readings (sensor frame; the crane start-up's calibration).
struct FtOffset {
  std::array<double, 3> force_N{};
  std::array<double, 3> torque_Nm{};
};

// Plausibility checks on the values of each frame (docs/FAULTS.md). Validated at configure time.
struct PlausibilityConfig {
  // Joint feedback: the position must lie within the model's limits plus this margin, rad (the
  // estimator's EstimatorConfig::joint_limit_margin_rad has the same default) ...
  double joint_limit_margin_rad = 0.1;
  // ... the reported speed and the position change since the last good frame, per elapsed time
  // (at least one feedback interval), must not exceed this, rad/s: iCub's leg motors reach
  // 7.6 rad/s (EstimatorConfig::max_joint_speed_radps).
  double max_joint_speed_radps = 20.0;
  // ... and the reported speed must agree with the position change since the last good frame
  // (over the time since it) within this, rad/s: a flipped high bit of the velocity word
  // (4.1 rad/s and up) would otherwise pass. The simulated touchdown changes a joint's speed by
  // up to 4.5 rad/s within one 1 ms frame, half of which shows in the difference.
  double max_velocity_mismatch_radps = 5.0;
  // F/T: a change of any force (torque) channel since the last good frame beyond this step per
  // frame interval (times the intervals since that frame) is a spike, N (N m). In the paper's
  // push experiment the simulated readings change by up to 367 N and 39.8 N m in one 1 ms frame
  // at the touchdown bounce, so the torque channels rely mostly on the full-scale check.
  double ft_max_force_step_N = 600.0;
  double ft_max_torque_step_Nm = 60.0;
  // A channel at this fraction of the board's full scale or beyond reads as saturated.
  double ft_full_scale_fraction = 0.999;
  // A frame received more than this many control periods before the read that takes it is a
  // backlog (the host did not read for that long: the process stalled), counted in
  // BusCounters::backlog_frames. Frames wait at most one period between two reads.
  double backlog_after_periods = 2.0;
};

// What the host knows of one board (diagnostics; the tick reads it, never allocates).
struct BoardHealth {
  bool seen = false;           // any frame from it since configure
  double last_frame_s = -1.0;  // receive time of the last frame, s (read()'s clock)
  bool firmware_ok = false;    // answered GET_FIRMWARE_VERSION with a compatible protocol
  FirmwareVersion firmware;
  ControlMode mode = ControlMode::kIdle;  // from STATUS or GET_CONTROL_MODE
  std::uint32_t fault_word = 0;           // the last STATUS's
  // A gap in one of its streams beyond the allowance was seen (latched: see RobotInterface);
  // silent_gap_s is that gap (between two frames' receive times, or the last one and a read).
  bool silent = false;
  double silent_gap_s = 0.0;
  bool implausible = false;  // its last feedback (a joint) or F/T frame failed the checks
};

struct BusCounters {
  DecodeCounters decode;              // by status
  std::uint64_t unknown_source = 0;   // decoded, but from an address the topology lacks here
  std::uint64_t unexpected = 0;       // decoded, known source, a message the host does not take
  std::uint64_t setpoint_frames = 0;  // sent by write()
  std::uint64_t send_failures = 0;    // frames the transport did not queue
  // Frames dropped by the plausibility checks (PlausibilityConfig).
  std::uint64_t encoder_out_of_range = 0;  // joint position beyond its limits plus the margin
  std::uint64_t encoder_jump = 0;          // position change or speed beyond the maximum speed
  std::uint64_t ft_spike = 0;              // F/T change beyond the step, or at full scale
  bool bus_off = false;                    // the transport reported bus-off at the last read()
  std::uint64_t bus_off_reads = 0;         // read() calls that found it off
  std::uint64_t silences = 0;              // boards latched silent (BoardHealth::silent)
  // Frames received more than PlausibilityConfig::backlog_after_periods before their read.
  std::uint64_t backlog_frames = 0;
};

class RobotInterface {
 public:
  // buses[i] carries topology.buses[i]; the transports must outlive the interface. Throws
  // std::invalid_argument when the counts differ, a transport is null or a config field is out
  // of range (naming it).
  RobotInterface(const Topology& topology, std::span<CanTransport* const> buses,
                 const StartupConfig& startup = {}, const PlausibilityConfig& plausibility = {});

  // Start-up: firmware versions (every board; protocol minor >= min_protocol_minor), broadcast
  // policies, joint_mode (joint boards, verified: torque, or position for the crane start-up),
  // PWM on and CONTROLLER_RUN, then every periodic stream seen. Call once per period with the
  // time; on kFailed, startup_error() names the bus, address, board and step.
  [[nodiscard]] SequenceStatus startup_step(double now_s) noexcept;
  // Shut-down: position control on every joint board (the boards hold position: the safe
  // state, verified; the switch from torque mode is bumpless, PROTOCOL.md section 2), then, once
  // `supported` (the robot on the crane or on the ground at rest), CONTROLLER_IDLE and PWM off.
  // hold_rad (joint order; nullptr: the angle at the switch): each board moves its reference
  // there at hold_speed_radps (POSITION_MOVE) as soon as it has switched. A board that has not
  // switched after the last attempt (silent, faulted, on a bus that is off), or that answered but
  // sends no feedback, does not fail the stop: the others hold, and it is reported
  // (shutdown_unheld_joints, shutdown_report).
  [[nodiscard]] SequenceStatus shutdown_step(double now_s, bool supported,
                                             const model::JointVector* hold_rad = nullptr,
                                             double hold_speed_radps = 0.2) noexcept;
  // The shut-down's switch is over: every joint board holds position or was given up.
  bool shutdown_holding() const noexcept;
  std::uint32_t shutdown_unheld_joints() const noexcept { return shutdown_unheld_; }  // bit j
  // The boards given up, named ("" when every board holds).
  const char* shutdown_report() const noexcept { return shutdown_report_.data(); }
  const char* startup_error() const noexcept { return error_.data(); }

  // Position mode: every joint board moves its reference to q_rad (joint order) at speed_radps
  // (POSITION_MOVE; one frame per board, no reply in the protocol).
  void move_to(const model::JointVector& q_rad, double speed_radps) noexcept;
  // From position to torque mode: SET_CONTROL_MODE torque on every joint board, read back.
  // write() the first setpoints before the first call and every period meanwhile: a board
  // starts from the setpoints it already holds.
  [[nodiscard]] SequenceStatus torque_switch_step(double now_s) noexcept;
  // Subtracted from every F/T reading from now on (index static_cast<int>(model::Foot)).
  void set_ft_offsets(const std::array<FtOffset, 2>& offsets) noexcept { ft_offsets_ = offsets; }
  const std::array<FtOffset, 2>& ft_offsets() const noexcept { return ft_offsets_; }

  // Drains every bus and fills sensors (time_s = now_s). Values keep their last good reading.
  // now_s must not decrease from one call to the next.
  void read(double now_s, control::SensorState& sensors) noexcept;
  // One setpoint frame per bus with joint boards, each torque clamped to its joint's limit.
  void write(const control::Command& command) noexcept;

  const Topology& topology() const noexcept { return topology_; }
  const PlausibilityConfig& plausibility() const noexcept { return plausibility_; }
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
    double silence_allowance_s = 0.0;  // the longest gap in a stream that is not silence
    // Latest values (SI) and when they arrived (receive times, read()'s clock).
    double position_rad = 0.0, velocity_radps = 0.0, torque_Nm = 0.0;
    double feedback_s = -1.0;       // the last feedback frame (silence)
    double good_feedback_s = -1.0;  // the last one that passed the checks (the values' age)
    bool feedback_implausible = false;
    std::array<double, 3> force_N{}, torque_ft_Nm{};
    double force_s = -1.0, torque_ft_s = -1.0;        // the last good frames (staleness, age)
    double force_rx_s = -1.0, torque_ft_rx_s = -1.0;  // the last frames (silence)
    bool force_saturated = false, torque_saturated = false;
    bool force_implausible = false, torque_implausible = false;
    std::array<double, 4> quaternion_wxyz{1.0, 0.0, 0.0, 0.0};
    std::array<double, 3> gyro_radps{}, accel_mps2{};
    double quaternion_s = -1.0, gyro_s = -1.0, accel_s = -1.0;
    // The read that took each stream's last frame (good ones for the F/T): feedback; force,
    // torque; quaternion, gyro, accelerometer. The start-up waits for frames read after a stage.
    std::array<double, 3> stream_read_s{-1.0, -1.0, -1.0};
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
  // t_s: the frame's receive time.
  void take(int bus, const Message& m, double t_s) noexcept;
  void take_joint_feedback(Board& b, BusCounters& c, const Message& m, double t_s) noexcept;
  void take_ft(Board& b, BusCounters& c, const Message& m, double t_s) noexcept;
  // A stream's gap from its last frame at last_s (< 0: none yet) to t_s (a frame or a read):
  // latches the board silent beyond its allowance.
  void check_gap(Board& b, double last_s, double t_s) noexcept;
  void check_silence(Board& b, double now_s) noexcept;
  Board* board_at(int bus, std::uint8_t address) noexcept;
  void send(int bus, const CanFrame& frame) noexcept;
  // Sends the stage's request to every board it concerns that has not replied; true when all
  // replied; after the last attempt fails the sequence, or with give_up returns true (the boards
  // that did not reply have replied == false).
  [[nodiscard]] bool request_stage(Sequence& seq, double now_s, const char* what,
                                   bool joint_boards_only, CanFrame (*make)(const Board&),
                                   bool give_up = false) noexcept;
  void report_unheld(const char* what) noexcept;  // shutdown_unheld_, shutdown_report_
  static CanFrame set_torque_mode(const Board& b) noexcept;
  static CanFrame set_position_mode(const Board& b) noexcept;
  void fail(Sequence& seq, const Board& b, const char* what) noexcept;
  // The common entry of both sequences: drains the buses; false once the sequence has ended.
  [[nodiscard]] bool enter_step(Sequence& seq, double now_s) noexcept;
  void next_stage(Sequence& seq, double now_s) noexcept;

  Topology topology_;
  std::vector<CanTransport*> buses_;
  StartupConfig startup_;
  PlausibilityConfig plausibility_;
  model::JointVector q_min_rad_ = model::JointVector::Zero();  // limits minus the margin
  model::JointVector q_max_rad_ = model::JointVector::Zero();  // plus the margin
  std::vector<Board> boards_;                                  // all buses, in topology order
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
  Sequence startup_seq_, shutdown_seq_, switch_seq_;
  std::array<FtOffset, 2> ft_offsets_{};
  std::array<char, 256> error_{};
  std::uint32_t shutdown_moved_ = 0;   // joints sent to the hold posture
  std::uint32_t shutdown_unheld_ = 0;  // joints whose board did not switch
  std::array<char, 256> shutdown_report_{};
  std::uint32_t saturated_ = 0;
  double period_s_ = 0.001;
  double read_s_ = -1.0;  // the time of the drain in progress
};

}  // namespace icub::firmware_if
