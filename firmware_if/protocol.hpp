// The iCub-style CAN protocol, version 1.1 (firmware_if/PROTOCOL.md): pure encode and decode of
// every message the host and the boards exchange. No I/O, no heap, no exceptions; the decoder
// rejects (and the counters count) what it does not accept and never reads past the DLC.
#pragma once

#include <array>
#include <cstdint>

#include "firmware_if/can_frame.hpp"

namespace icub::firmware_if {

inline constexpr std::uint8_t kProtocolMajor = 1;
// 1.1 added POSITION_MOVE (the crane start-up's homing needs a board that speaks minor >= 1).
inline constexpr std::uint8_t kProtocolMinor = 1;

// Polling motor-control commands (byte 0, bits 6..0; bit 7 selects the second axis).
enum class MotorCommand : std::uint8_t {
  kControllerRun = 1,
  kControllerIdle = 2,
  kEnablePwmPad = 5,
  kDisablePwmPad = 6,
  kGetControlMode = 7,
  kSetControlMode = 9,
  kPositionMove = 27,  // since 1.1
  kSetBroadcastPolicy = 73,
  kGetFirmwareVersion = 91,
};

enum class ControlMode : std::uint8_t {
  kIdle = 0x00,
  kPosition = 0x01,
  kVelocity = 0x02,
  kTorque = 0x03,
  kCurrent = 0x06,
  kHwFault = 0xA0,
};
bool is_control_mode(std::uint8_t value) noexcept;
const char* control_mode_name(ControlMode mode) noexcept;

// Periodic message types (identifier bits 3..0).
inline constexpr std::uint8_t kTypeJointFeedback = 0;     // class 1, board -> host
inline constexpr std::uint8_t kTypeJointStatus = 3;       // class 1, board -> host
inline constexpr std::uint8_t kTypeTorqueSetpoints = 15;  // class 1, host -> boards (0x10F)
inline constexpr std::uint8_t kTypeFtForce = 0xA;         // class 3
inline constexpr std::uint8_t kTypeFtTorque = 0xB;        // class 3
inline constexpr std::uint8_t kTypeImuGyro = 0;           // class 5
inline constexpr std::uint8_t kTypeImuAccelerometer = 1;  // class 5
inline constexpr std::uint8_t kTypeImuQuaternion = 4;     // class 5

// SET_BCAST_POLICY mask: bit k enables periodic type k of the board's class.
inline constexpr std::uint32_t kBroadcastFeedback = 1u << kTypeJointFeedback;
inline constexpr std::uint32_t kBroadcastStatus = 1u << kTypeJointStatus;

// STATUS fault word bits.
enum JointFaultBit : std::uint32_t {
  kJointFaultOverCurrent = 1u << 4,
  kJointFaultOverVoltage = 1u << 5,
  kJointFaultUnderVoltage = 1u << 6,
  kJointFaultExternal = 1u << 7,
  kJointFaultOverHeating = 1u << 9,
  kJointFaultSetpointExpired = 1u << 14,
  kJointFaultI2tFailure = 1u << 22,
};

// Scalings (PROTOCOL.md section 3).
inline constexpr double kTorqueNmPerBit = 0.002;       // setpoints and measured joint torque
inline constexpr double kVelocityRadpsPerBit = 0.001;  // joint velocity
inline constexpr double kIcubDegRad = 6.283185307179586 / 65536.0;  // 1 icubdeg, position
inline constexpr double kQuaternionPerBit = 1.0 / 16384.0;          // Q14
inline constexpr double kGyroRadpsPerBit = 2000.0 / 32768.0 * 3.141592653589793 / 180.0;
inline constexpr double kAccelMps2PerBit = 16.0 * 9.80665 / 32768.0;  // +-16 g
inline constexpr double kFtRawZero = 32768.0;                         // 0x8000

// The firmware identity a board reports, and the protocol version the host asks for.
struct FirmwareVersion {
  std::uint8_t board_type = 0;
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t build = 0;
  std::uint8_t protocol_major = 0;
  std::uint8_t protocol_minor = 0;
  bool protocol_compatible = false;  // the board's verdict on the host's version
};

enum class MessageKind : std::uint8_t {
  kControllerRun,         // host -> board
  kControllerIdle,        // host -> board
  kEnablePwmPad,          // host -> board
  kDisablePwmPad,         // host -> board
  kGetControlMode,        // host -> board (DLC 1)
  kControlModeReply,      // board -> host (DLC 2)
  kSetControlMode,        // host -> board
  kSetBroadcastPolicy,    // host -> board
  kGetFirmwareVersion,    // host -> board (DLC 3: the host's protocol version)
  kFirmwareVersionReply,  // board -> host (DLC 8)
  kTorqueSetpoints,       // host -> joint boards, periodic
  kJointFeedback,         // joint board -> host, periodic
  kJointStatus,           // joint board -> host, periodic at a low rate and at once on a change
  kFtForce,               // strain board -> host, periodic
  kFtTorque,              // strain board -> host, periodic
  kImuQuaternion,         // inertial board -> host, periodic
  kImuGyro,               // inertial board -> host, periodic
  kImuAccelerometer,      // inertial board -> host, periodic
  kPositionMove,          // host -> board (DLC 7), since 1.1
};
inline constexpr int kNumMessageKinds = 19;
const char* message_kind_name(MessageKind kind) noexcept;

// A decoded message: the kind says which fields hold it (the rest stay default).
struct Message {
  MessageKind kind = MessageKind::kControllerRun;
  std::uint8_t source = 0;       // sender address, 0..15
  std::uint8_t destination = 0;  // polling: addressee (15 = broadcast); periodic: 15
  std::uint8_t axis = 0;         // polling motor control: 0 or 1

  ControlMode control_mode =
      ControlMode::kIdle;            // kSetControlMode, kControlModeReply, kJointStatus
  std::uint32_t broadcast_mask = 0;  // kSetBroadcastPolicy
  FirmwareVersion firmware;          // kGetFirmwareVersion (protocol fields), kFirmwareVersionReply

  // kTorqueSetpoints: the four words (board address a reads word a - 1), raw and in N m.
  std::array<std::int16_t, 4> setpoint_raw{};
  std::array<double, 4> setpoint_Nm{};

  // kJointFeedback; kPositionMove: the target (position fields) and the move's reference speed
  // (velocity_radps, > 0)
  double torque_Nm = 0.0;
  double velocity_radps = 0.0;
  double position_rad = 0.0;
  std::int32_t position_icubdeg = 0;

  // kJointStatus
  std::uint8_t encoder_state = 0;
  std::int16_t pwm = 0;
  std::uint32_t fault_word = 0;  // JointFaultBit mask

  // kFtForce / kFtTorque: raw channels and their value as a fraction of full scale, [-1, 1).
  std::array<std::uint16_t, 3> ft_raw{};
  std::array<double, 3> ft_fraction{};
  bool ft_has_saturation = false;  // the optional 7th byte was present
  std::uint8_t ft_saturation = 0;  // bit k: channel k saturated

  // kImuQuaternion: w, x, y, z (unit within 10%); kImuGyro rad/s, kImuAccelerometer m/s^2: x, y, z.
  std::array<double, 4> imu{};
};

enum class DecodeStatus : std::uint8_t {
  kOk,
  kUnsupportedFrame,  // extended or remote frame, or a DLC above 8
  kUnknownClass,      // a class this version does not speak (4, 6, the bootloader's 7)
  kUnknownType,       // a periodic type, or polling command, the class does not define
  kWrongDlc,          // a known message with the wrong data length
  kOutOfRange,        // a field outside its domain (control mode, quaternion norm, addresses,
                      // a POSITION_MOVE speed <= 0)
};
inline constexpr int kNumDecodeStatuses = 6;
const char* decode_status_name(DecodeStatus status) noexcept;

// Decodes one frame. On kOk `out` holds the message; otherwise `out` is unspecified.
[[nodiscard]] DecodeStatus decode(const CanFrame& frame, Message& out) noexcept;

// Decoded and rejected frames, by status (index static_cast<int>(DecodeStatus)).
struct DecodeCounters {
  std::array<std::uint64_t, kNumDecodeStatuses> by_status{};
  std::uint64_t rejected() const noexcept;
  std::uint64_t total() const noexcept;
};
[[nodiscard]] DecodeStatus decode(const CanFrame& frame, Message& out,
                                  DecodeCounters& counters) noexcept;

// --- Encoding. Addresses are masked to 4 bits; axis to 1 bit. -----------------------------------

// Polling motor-control frames from the host (source 0) to `board` (15 = all).
CanFrame encode_motor_command(MotorCommand command, std::uint8_t board,
                              std::uint8_t axis = 0) noexcept;
CanFrame encode_set_control_mode(std::uint8_t board, ControlMode mode,
                                 std::uint8_t axis = 0) noexcept;
CanFrame encode_set_broadcast_policy(std::uint8_t board, std::uint32_t mask) noexcept;
CanFrame encode_get_firmware_version(std::uint8_t board) noexcept;  // with this protocol version
// POSITION_MOVE (since 1.1): move to position_rad (sent in icubdeg, rounded, clamped to the
// int32) with the reference speed speed_radps (1 mrad/s per bit, rounded and clamped to [1, 32767]
// bits: a zero, negative or non-finite speed is sent as the slowest, 1 mrad/s). A non-finite
// position is sent as 0: the caller passes finite targets.
CanFrame encode_position_move(std::uint8_t board, double position_rad, double speed_radps,
                              std::uint8_t axis = 0) noexcept;

// Replies from `board` to the host.
CanFrame encode_control_mode_reply(std::uint8_t board, ControlMode mode,
                                   std::uint8_t axis = 0) noexcept;
CanFrame encode_firmware_version_reply(std::uint8_t board, const FirmwareVersion& version) noexcept;

// The host's periodic setpoint frame (ID 0x10F): word k for the board at address k + 1. Each
// torque is clamped to +-limit_Nm[k] (and to the word's range) and rounded to the nearest bit;
// non-finite torques and limits send 0. saturated (optional): bit k set when word k was clamped
// or not finite.
CanFrame encode_torque_setpoints(const std::array<double, 4>& tau_Nm,
                                 const std::array<double, 4>& limit_Nm,
                                 std::uint8_t* saturated = nullptr) noexcept;

// A joint board's feedback: values clamped to the fields' ranges (position wraps nowhere: an
// int32 of icubdeg spans +-32768 turns).
CanFrame encode_joint_feedback(std::uint8_t board, double torque_Nm, double velocity_radps,
                               double position_rad) noexcept;
CanFrame encode_joint_status(std::uint8_t board, ControlMode mode, std::uint8_t encoder_state,
                             std::int16_t pwm, std::uint32_t fault_word) noexcept;

// A strain board's force (channels 0-2) or torque (3-5) frame: value = fraction * full_scale,
// fraction = (raw - 0x8000) / 0x8000. Values beyond full scale are clamped and flagged in the
// optional 7th byte (written when with_saturation_byte).
CanFrame encode_ft(std::uint8_t board, bool torque, const std::array<double, 3>& value,
                   double full_scale, bool with_saturation_byte = true) noexcept;

// An inertial board's frames (quaternion w, x, y, z; gyro rad/s; accelerometer m/s^2).
CanFrame encode_imu_quaternion(std::uint8_t board, const std::array<double, 4>& wxyz) noexcept;
CanFrame encode_imu_vector(std::uint8_t board, bool accelerometer,
                           const std::array<double, 3>& xyz) noexcept;

// Conversions shared by the codec and its users.
std::int16_t torque_to_raw(double tau_Nm, double limit_Nm, bool& saturated) noexcept;
std::uint16_t ft_to_raw(double value, double full_scale, bool& saturated) noexcept;
inline double ft_from_raw(std::uint16_t raw, double full_scale) noexcept {
  return (static_cast<double>(raw) - kFtRawZero) / kFtRawZero * full_scale;
}

}  // namespace icub::firmware_if
