#include "firmware_if/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace icub::firmware_if {
namespace {

// Little-endian fields. The decoder only calls them below a checked DLC.
void put_u16(CanFrame& f, int at, std::uint16_t v) noexcept {
  f.data[static_cast<std::size_t>(at)] = static_cast<std::uint8_t>(v & 0xFFu);
  f.data[static_cast<std::size_t>(at + 1)] = static_cast<std::uint8_t>(v >> 8);
}
void put_i16(CanFrame& f, int at, std::int16_t v) noexcept {
  put_u16(f, at, static_cast<std::uint16_t>(v));
}
void put_u32(CanFrame& f, int at, std::uint32_t v) noexcept {
  put_u16(f, at, static_cast<std::uint16_t>(v & 0xFFFFu));
  put_u16(f, at + 2, static_cast<std::uint16_t>(v >> 16));
}
std::uint16_t get_u16(const CanFrame& f, int at) noexcept {
  return static_cast<std::uint16_t>(f.data[static_cast<std::size_t>(at)] |
                                    (f.data[static_cast<std::size_t>(at + 1)] << 8));
}
std::int16_t get_i16(const CanFrame& f, int at) noexcept {
  return static_cast<std::int16_t>(get_u16(f, at));
}
std::uint32_t get_u32(const CanFrame& f, int at) noexcept {
  return static_cast<std::uint32_t>(get_u16(f, at)) |
         (static_cast<std::uint32_t>(get_u16(f, at + 2)) << 16);
}

CanFrame frame(MessageClass c, std::uint8_t source, std::uint8_t low, int dlc) noexcept {
  CanFrame f;
  f.id = make_can_id(c, source, low);
  f.dlc = static_cast<std::uint8_t>(dlc);
  return f;
}

// Rounds to the nearest integer in [lo, hi]; NaN -> 0 (flagged).
template <typename Int>
Int saturate_round(double x, double lo, double hi, bool& saturated) noexcept {
  if (!std::isfinite(x)) {
    saturated = true;
    return Int{0};
  }
  const double r = std::nearbyint(x);
  saturated = r < lo || r > hi;
  return static_cast<Int>(std::clamp(r, lo, hi));
}

std::int16_t i16_of(double x) noexcept {
  bool ignored = false;
  return saturate_round<std::int16_t>(x, -32768.0, 32767.0, ignored);
}

std::uint8_t polling_byte0(MotorCommand command, std::uint8_t axis) noexcept {
  return static_cast<std::uint8_t>((static_cast<unsigned>(command) & 0x7Fu) | ((axis & 1u) << 7));
}

[[nodiscard]] DecodeStatus decode_polling_motor(const CanFrame& f, const CanId& id,
                                                Message& m) noexcept {
  if (f.dlc < 1) return DecodeStatus::kWrongDlc;
  m.destination = id.low;
  m.axis = static_cast<std::uint8_t>(f.data[0] >> 7);
  const std::uint8_t command = f.data[0] & 0x7Fu;
  auto need = [&](int dlc) { return f.dlc == dlc; };
  switch (command) {
    case static_cast<std::uint8_t>(MotorCommand::kControllerRun):
      m.kind = MessageKind::kControllerRun;
      return need(1) ? DecodeStatus::kOk : DecodeStatus::kWrongDlc;
    case static_cast<std::uint8_t>(MotorCommand::kControllerIdle):
      m.kind = MessageKind::kControllerIdle;
      return need(1) ? DecodeStatus::kOk : DecodeStatus::kWrongDlc;
    case static_cast<std::uint8_t>(MotorCommand::kEnablePwmPad):
      m.kind = MessageKind::kEnablePwmPad;
      return need(1) ? DecodeStatus::kOk : DecodeStatus::kWrongDlc;
    case static_cast<std::uint8_t>(MotorCommand::kDisablePwmPad):
      m.kind = MessageKind::kDisablePwmPad;
      return need(1) ? DecodeStatus::kOk : DecodeStatus::kWrongDlc;
    case static_cast<std::uint8_t>(MotorCommand::kGetControlMode):
      if (f.dlc == 1) {
        m.kind = MessageKind::kGetControlMode;
        return DecodeStatus::kOk;
      }
      if (f.dlc != 2) return DecodeStatus::kWrongDlc;
      m.kind = MessageKind::kControlModeReply;
      if (!is_control_mode(f.data[1])) return DecodeStatus::kOutOfRange;
      m.control_mode = static_cast<ControlMode>(f.data[1]);
      return DecodeStatus::kOk;
    case static_cast<std::uint8_t>(MotorCommand::kSetControlMode):
      m.kind = MessageKind::kSetControlMode;
      if (!need(2)) return DecodeStatus::kWrongDlc;
      if (!is_control_mode(f.data[1])) return DecodeStatus::kOutOfRange;
      m.control_mode = static_cast<ControlMode>(f.data[1]);
      return DecodeStatus::kOk;
    case static_cast<std::uint8_t>(MotorCommand::kPositionMove): {
      m.kind = MessageKind::kPositionMove;
      if (!need(7)) return DecodeStatus::kWrongDlc;
      const std::int16_t speed = get_i16(f, 5);
      if (speed <= 0) return DecodeStatus::kOutOfRange;  // a move needs a speed
      m.position_icubdeg = static_cast<std::int32_t>(get_u32(f, 1));
      m.position_rad = kIcubDegRad * m.position_icubdeg;
      m.velocity_radps = kVelocityRadpsPerBit * speed;
      return DecodeStatus::kOk;
    }
    case static_cast<std::uint8_t>(MotorCommand::kSetBroadcastPolicy):
      m.kind = MessageKind::kSetBroadcastPolicy;
      if (!need(5)) return DecodeStatus::kWrongDlc;
      m.broadcast_mask = get_u32(f, 1);
      return DecodeStatus::kOk;
    case static_cast<std::uint8_t>(MotorCommand::kGetFirmwareVersion):
      if (f.dlc == 3) {
        m.kind = MessageKind::kGetFirmwareVersion;
        m.firmware.protocol_major = f.data[1];
        m.firmware.protocol_minor = f.data[2];
        return DecodeStatus::kOk;
      }
      if (f.dlc != 8) return DecodeStatus::kWrongDlc;
      m.kind = MessageKind::kFirmwareVersionReply;
      if (f.data[7] > 1) return DecodeStatus::kOutOfRange;
      m.firmware = {f.data[1], f.data[2], f.data[3],     f.data[4],
                    f.data[5], f.data[6], f.data[7] == 1};
      return DecodeStatus::kOk;
    default:
      return DecodeStatus::kUnknownType;
  }
}

[[nodiscard]] DecodeStatus decode_periodic_motor(const CanFrame& f, const CanId& id,
                                                 Message& m) noexcept {
  switch (id.low) {
    case kTypeTorqueSetpoints:
      m.kind = MessageKind::kTorqueSetpoints;
      if (f.dlc != 8) return DecodeStatus::kWrongDlc;
      if (id.source != kHostAddress) return DecodeStatus::kOutOfRange;
      for (int k = 0; k < 4; ++k) {
        const auto u = static_cast<std::size_t>(k);
        m.setpoint_raw[u] = get_i16(f, 2 * k);
        m.setpoint_Nm[u] = kTorqueNmPerBit * m.setpoint_raw[u];
      }
      return DecodeStatus::kOk;
    case kTypeJointFeedback:
      m.kind = MessageKind::kJointFeedback;
      if (f.dlc != 8) return DecodeStatus::kWrongDlc;
      m.torque_Nm = kTorqueNmPerBit * get_i16(f, 0);
      m.velocity_radps = kVelocityRadpsPerBit * get_i16(f, 2);
      m.position_icubdeg = static_cast<std::int32_t>(get_u32(f, 4));
      m.position_rad = kIcubDegRad * m.position_icubdeg;
      return DecodeStatus::kOk;
    case kTypeJointStatus:
      m.kind = MessageKind::kJointStatus;
      if (f.dlc != 8) return DecodeStatus::kWrongDlc;
      if (!is_control_mode(f.data[0])) return DecodeStatus::kOutOfRange;
      m.control_mode = static_cast<ControlMode>(f.data[0]);
      m.encoder_state = f.data[1];
      m.pwm = get_i16(f, 2);
      m.fault_word = get_u32(f, 4);
      return DecodeStatus::kOk;
    default:
      return DecodeStatus::kUnknownType;
  }
}

[[nodiscard]] DecodeStatus decode_periodic_analog(const CanFrame& f, const CanId& id,
                                                  Message& m) noexcept {
  if (id.low != kTypeFtForce && id.low != kTypeFtTorque) return DecodeStatus::kUnknownType;
  m.kind = id.low == kTypeFtForce ? MessageKind::kFtForce : MessageKind::kFtTorque;
  if (f.dlc != 6 && f.dlc != 7) return DecodeStatus::kWrongDlc;
  for (int k = 0; k < 3; ++k) {
    const auto u = static_cast<std::size_t>(k);
    m.ft_raw[u] = get_u16(f, 2 * k);
    m.ft_fraction[u] = (static_cast<double>(m.ft_raw[u]) - kFtRawZero) / kFtRawZero;
  }
  m.ft_has_saturation = f.dlc == 7;
  m.ft_saturation = m.ft_has_saturation ? f.data[6] : 0;
  if ((m.ft_saturation & ~0x7u) != 0) return DecodeStatus::kOutOfRange;
  return DecodeStatus::kOk;
}

[[nodiscard]] DecodeStatus decode_inertial(const CanFrame& f, const CanId& id,
                                           Message& m) noexcept {
  switch (id.low) {
    case kTypeImuQuaternion: {
      m.kind = MessageKind::kImuQuaternion;
      if (f.dlc != 8) return DecodeStatus::kWrongDlc;
      double n2 = 0.0;
      for (int k = 0; k < 4; ++k) {
        const double c = kQuaternionPerBit * get_i16(f, 2 * k);
        m.imu[static_cast<std::size_t>(k)] = c;
        n2 += c * c;
      }
      // A unit quaternion in Q14 rounds to a norm within 1e-4 of 1; 10% means a broken sender.
      if (n2 < 0.81 || n2 > 1.21) return DecodeStatus::kOutOfRange;
      return DecodeStatus::kOk;
    }
    case kTypeImuGyro:
    case kTypeImuAccelerometer: {
      const bool accel = id.low == kTypeImuAccelerometer;
      m.kind = accel ? MessageKind::kImuAccelerometer : MessageKind::kImuGyro;
      if (f.dlc != 6) return DecodeStatus::kWrongDlc;
      const double scale = accel ? kAccelMps2PerBit : kGyroRadpsPerBit;
      for (int k = 0; k < 3; ++k) m.imu[static_cast<std::size_t>(k)] = scale * get_i16(f, 2 * k);
      m.imu[3] = 0.0;
      return DecodeStatus::kOk;
    }
    default:
      return DecodeStatus::kUnknownType;
  }
}

}  // namespace

bool is_control_mode(std::uint8_t value) noexcept {
  switch (value) {
    case 0x00:
    case 0x01:
    case 0x02:
    case 0x03:
    case 0x06:
    case 0xA0:
      return true;
    default:
      return false;
  }
}

const char* control_mode_name(ControlMode mode) noexcept {
  switch (mode) {
    case ControlMode::kIdle:
      return "idle";
    case ControlMode::kPosition:
      return "position";
    case ControlMode::kVelocity:
      return "velocity";
    case ControlMode::kTorque:
      return "torque";
    case ControlMode::kCurrent:
      return "current";
    case ControlMode::kHwFault:
      return "hw_fault";
  }
  return "unknown";
}

const char* message_kind_name(MessageKind kind) noexcept {
  static constexpr const char* kNames[kNumMessageKinds] = {
      "CONTROLLER_RUN",         "CONTROLLER_IDLE",  "ENABLE_PWM_PAD",
      "DISABLE_PWM_PAD",        "GET_CONTROL_MODE", "CONTROL_MODE_REPLY",
      "SET_CONTROL_MODE",       "SET_BCAST_POLICY", "GET_FIRMWARE_VERSION",
      "FIRMWARE_VERSION_REPLY", "TORQUE_SETPOINTS", "JOINT_FEEDBACK",
      "JOINT_STATUS",           "FT_FORCE",         "FT_TORQUE",
      "IMU_QUATERNION",         "IMU_GYRO",         "IMU_ACCELEROMETER",
      "POSITION_MOVE"};
  const auto k = static_cast<int>(kind);
  return k >= 0 && k < kNumMessageKinds ? kNames[k] : "unknown";
}

const char* decode_status_name(DecodeStatus status) noexcept {
  switch (status) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kUnsupportedFrame:
      return "unsupported frame";
    case DecodeStatus::kUnknownClass:
      return "unknown class";
    case DecodeStatus::kUnknownType:
      return "unknown type";
    case DecodeStatus::kWrongDlc:
      return "wrong DLC";
    case DecodeStatus::kOutOfRange:
      return "out of range";
  }
  return "unknown";
}

DecodeStatus decode(const CanFrame& f, Message& m) noexcept {
  if (f.id > kMaxStandardId || f.dlc > kMaxDataBytes) return DecodeStatus::kUnsupportedFrame;
  m = Message{};
  const CanId id = split_can_id(f.id);
  m.source = id.source;
  m.destination = kBroadcastAddress;
  switch (id.message_class) {
    case static_cast<std::uint8_t>(MessageClass::kPollingMotorControl):
      return decode_polling_motor(f, id, m);
    case static_cast<std::uint8_t>(MessageClass::kPeriodicMotorControl):
      return decode_periodic_motor(f, id, m);
    case static_cast<std::uint8_t>(MessageClass::kPeriodicAnalogSensor):
      return decode_periodic_analog(f, id, m);
    case static_cast<std::uint8_t>(MessageClass::kPeriodicInertial):
      return decode_inertial(f, id, m);
    default:  // polling analog sensor and bootloader: not in this version
      return DecodeStatus::kUnknownClass;
  }
}

std::uint64_t DecodeCounters::rejected() const noexcept { return total() - by_status[0]; }

std::uint64_t DecodeCounters::total() const noexcept {
  std::uint64_t n = 0;
  for (const std::uint64_t c : by_status) n += c;
  return n;
}

DecodeStatus decode(const CanFrame& frame, Message& out, DecodeCounters& counters) noexcept {
  const DecodeStatus s = decode(frame, out);
  ++counters.by_status[static_cast<std::size_t>(s)];
  return s;
}

CanFrame encode_motor_command(MotorCommand command, std::uint8_t board,
                              std::uint8_t axis) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, kHostAddress, board, 1);
  f.data[0] = polling_byte0(command, axis);
  return f;
}

CanFrame encode_set_control_mode(std::uint8_t board, ControlMode mode, std::uint8_t axis) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, kHostAddress, board, 2);
  f.data[0] = polling_byte0(MotorCommand::kSetControlMode, axis);
  f.data[1] = static_cast<std::uint8_t>(mode);
  return f;
}

CanFrame encode_set_broadcast_policy(std::uint8_t board, std::uint32_t mask) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, kHostAddress, board, 5);
  f.data[0] = polling_byte0(MotorCommand::kSetBroadcastPolicy, 0);
  put_u32(f, 1, mask);
  return f;
}

CanFrame encode_get_firmware_version(std::uint8_t board) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, kHostAddress, board, 3);
  f.data[0] = polling_byte0(MotorCommand::kGetFirmwareVersion, 0);
  f.data[1] = kProtocolMajor;
  f.data[2] = kProtocolMinor;
  return f;
}

CanFrame encode_position_move(std::uint8_t board, double position_rad, double speed_radps,
                              std::uint8_t axis) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, kHostAddress, board, 7);
  f.data[0] = polling_byte0(MotorCommand::kPositionMove, axis);
  bool ignored = false;
  const auto pos = saturate_round<std::int32_t>(
      position_rad / kIcubDegRad, static_cast<double>(std::numeric_limits<std::int32_t>::min()),
      static_cast<double>(std::numeric_limits<std::int32_t>::max()), ignored);
  put_u32(f, 1, static_cast<std::uint32_t>(pos));
  // The decoder rejects a speed <= 0: the slowest move is sent instead of an invalid frame.
  const double bits = std::isfinite(speed_radps) ? speed_radps / kVelocityRadpsPerBit : 1.0;
  put_i16(f, 5, saturate_round<std::int16_t>(std::max(bits, 1.0), 1.0, 32767.0, ignored));
  return f;
}

CanFrame encode_control_mode_reply(std::uint8_t board, ControlMode mode,
                                   std::uint8_t axis) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, board, kHostAddress, 2);
  f.data[0] = polling_byte0(MotorCommand::kGetControlMode, axis);
  f.data[1] = static_cast<std::uint8_t>(mode);
  return f;
}

CanFrame encode_firmware_version_reply(std::uint8_t board, const FirmwareVersion& v) noexcept {
  CanFrame f = frame(MessageClass::kPollingMotorControl, board, kHostAddress, 8);
  f.data = {polling_byte0(MotorCommand::kGetFirmwareVersion, 0),
            v.board_type,
            v.major,
            v.minor,
            v.build,
            v.protocol_major,
            v.protocol_minor,
            static_cast<std::uint8_t>(v.protocol_compatible ? 1 : 0)};
  return f;
}

std::int16_t torque_to_raw(double tau_Nm, double limit_Nm, bool& saturated) noexcept {
  if (!std::isfinite(tau_Nm) || !std::isfinite(limit_Nm) || limit_Nm < 0.0) {
    saturated = true;
    return 0;
  }
  const double lim = std::min(limit_Nm, 32767.0 * kTorqueNmPerBit);
  const double clamped = std::clamp(tau_Nm, -lim, lim);
  // The limit itself may fall between two bits: round toward zero there, so the word never
  // asks for more than the limit.
  double bits = std::nearbyint(clamped / kTorqueNmPerBit);
  if (std::abs(bits) * kTorqueNmPerBit > lim) bits -= std::copysign(1.0, bits);
  saturated = clamped != tau_Nm;
  return static_cast<std::int16_t>(bits);
}

CanFrame encode_torque_setpoints(const std::array<double, 4>& tau_Nm,
                                 const std::array<double, 4>& limit_Nm,
                                 std::uint8_t* saturated) noexcept {
  CanFrame f = frame(MessageClass::kPeriodicMotorControl, kHostAddress, kTypeTorqueSetpoints, 8);
  std::uint8_t flags = 0;
  for (int k = 0; k < 4; ++k) {
    const auto u = static_cast<std::size_t>(k);
    bool s = false;
    put_i16(f, 2 * k, torque_to_raw(tau_Nm[u], limit_Nm[u], s));
    if (s) flags = static_cast<std::uint8_t>(flags | (1u << k));
  }
  if (saturated != nullptr) *saturated = flags;
  return f;
}

CanFrame encode_joint_feedback(std::uint8_t board, double torque_Nm, double velocity_radps,
                               double position_rad) noexcept {
  CanFrame f = frame(MessageClass::kPeriodicMotorControl, board, kTypeJointFeedback, 8);
  put_i16(f, 0, i16_of(torque_Nm / kTorqueNmPerBit));
  put_i16(f, 2, i16_of(velocity_radps / kVelocityRadpsPerBit));
  bool ignored = false;
  const auto pos = saturate_round<std::int32_t>(
      position_rad / kIcubDegRad, static_cast<double>(std::numeric_limits<std::int32_t>::min()),
      static_cast<double>(std::numeric_limits<std::int32_t>::max()), ignored);
  put_u32(f, 4, static_cast<std::uint32_t>(pos));
  return f;
}

CanFrame encode_joint_status(std::uint8_t board, ControlMode mode, std::uint8_t encoder_state,
                             std::int16_t pwm, std::uint32_t fault_word) noexcept {
  CanFrame f = frame(MessageClass::kPeriodicMotorControl, board, kTypeJointStatus, 8);
  f.data[0] = static_cast<std::uint8_t>(mode);
  f.data[1] = encoder_state;
  put_i16(f, 2, pwm);
  put_u32(f, 4, fault_word);
  return f;
}

std::uint16_t ft_to_raw(double value, double full_scale, bool& saturated) noexcept {
  if (!std::isfinite(value) || !(full_scale > 0.0) || !std::isfinite(full_scale)) {
    saturated = true;
    return static_cast<std::uint16_t>(kFtRawZero);
  }
  return saturate_round<std::uint16_t>(value / full_scale * kFtRawZero + kFtRawZero, 0.0, 65535.0,
                                       saturated);
}

CanFrame encode_ft(std::uint8_t board, bool torque, const std::array<double, 3>& value,
                   double full_scale, bool with_saturation_byte) noexcept {
  CanFrame f = frame(MessageClass::kPeriodicAnalogSensor, board,
                     torque ? kTypeFtTorque : kTypeFtForce, with_saturation_byte ? 7 : 6);
  std::uint8_t flags = 0;
  for (int k = 0; k < 3; ++k) {
    bool s = false;
    put_u16(f, 2 * k, ft_to_raw(value[static_cast<std::size_t>(k)], full_scale, s));
    if (s) flags = static_cast<std::uint8_t>(flags | (1u << k));
  }
  if (with_saturation_byte) f.data[6] = flags;
  return f;
}

CanFrame encode_imu_quaternion(std::uint8_t board, const std::array<double, 4>& wxyz) noexcept {
  CanFrame f = frame(MessageClass::kPeriodicInertial, board, kTypeImuQuaternion, 8);
  for (int k = 0; k < 4; ++k)
    put_i16(f, 2 * k, i16_of(wxyz[static_cast<std::size_t>(k)] / kQuaternionPerBit));
  return f;
}

CanFrame encode_imu_vector(std::uint8_t board, bool accelerometer,
                           const std::array<double, 3>& xyz) noexcept {
  CanFrame f = frame(MessageClass::kPeriodicInertial, board,
                     accelerometer ? kTypeImuAccelerometer : kTypeImuGyro, 6);
  const double scale = accelerometer ? kAccelMps2PerBit : kGyroRadpsPerBit;
  for (int k = 0; k < 3; ++k) put_i16(f, 2 * k, i16_of(xyz[static_cast<std::size_t>(k)] / scale));
  return f;
}

}  // namespace icub::firmware_if
