// firmware_if/protocol.hpp against firmware_if/PROTOCOL.md: golden byte vectors written out by
// hand from the document (the arithmetic in the comments), round trips over random values,
// rejection of wrong DLCs, unknown classes and types and out-of-range fields, and no heap.
#include "firmware_if/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "model/model.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::firmware_if {
namespace {

CanFrame bytes(std::uint16_t id, std::initializer_list<int> data) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(data.size());
  std::size_t k = 0;
  for (const int b : data) f.data[k++] = static_cast<std::uint8_t>(b);
  return f;
}

std::string hex(const CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%03X#", f.id);
  for (int k = 0; k < f.dlc && k < 8; ++k)
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X",
                       f.data[static_cast<std::size_t>(k)]);
  return buf;
}

#define EXPECT_FRAME(actual, expected) EXPECT_EQ(hex(actual), hex(expected))

Message decoded(const CanFrame& f) {
  Message m;
  const DecodeStatus s = decode(f, m);
  EXPECT_EQ(s, DecodeStatus::kOk) << hex(f) << ": " << decode_status_name(s);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Identifiers and wire time.

TEST(CanId, SplitsClassSourceAndLowNibble) {
  EXPECT_EQ(make_can_id(MessageClass::kPeriodicMotorControl, kHostAddress, 15), 0x10F);
  EXPECT_EQ(make_can_id(MessageClass::kPollingMotorControl, 2, kHostAddress), 0x020);
  EXPECT_EQ(make_can_id(MessageClass::kPeriodicInertial, 14, 4), 0x5E4);
  const CanId id = split_can_id(0x3DA);
  EXPECT_EQ(id.message_class, 3);
  EXPECT_EQ(id.source, 13);
  EXPECT_EQ(id.low, 10);
  EXPECT_EQ(make_can_id(MessageClass::kBootloader, 0x1F, 0x1F), 0x7FF);  // fields masked
}

TEST(CanId, WorstCaseFrameBits) {
  // firmware_if/PROTOCOL.md: 34 + 8 s + 13 + floor((34 + 8 s - 1) / 4).
  EXPECT_EQ(worst_case_frame_bits(0), 34 + 13 + 8);
  EXPECT_EQ(worst_case_frame_bits(1), 42 + 13 + 10);
  EXPECT_EQ(worst_case_frame_bits(6), 82 + 13 + 20);
  EXPECT_EQ(worst_case_frame_bits(8), 135);  // 135 us at 1 Mbit/s
  for (int s = 0; s <= 8; ++s) EXPECT_LE(worst_case_frame_bits(s), 55 + 10 * s);
}

// ---------------------------------------------------------------------------------------------
// Polling motor control (class 0): ID = source << 4 | destination.

TEST(ProtocolGolden, PollingCommandsFromTheHost) {
  EXPECT_FRAME(encode_motor_command(MotorCommand::kControllerRun, 3), bytes(0x003, {0x01}));
  EXPECT_FRAME(encode_motor_command(MotorCommand::kControllerRun, 3, 1), bytes(0x003, {0x81}));
  EXPECT_FRAME(encode_motor_command(MotorCommand::kControllerIdle, 3), bytes(0x003, {0x02}));
  EXPECT_FRAME(encode_motor_command(MotorCommand::kEnablePwmPad, 5), bytes(0x005, {0x05}));
  EXPECT_FRAME(encode_motor_command(MotorCommand::kDisablePwmPad, 5), bytes(0x005, {0x06}));
  EXPECT_FRAME(encode_motor_command(MotorCommand::kGetControlMode, 2), bytes(0x002, {0x07}));
  EXPECT_FRAME(encode_motor_command(MotorCommand::kControllerIdle, kBroadcastAddress),
               bytes(0x00F, {0x02}));
  EXPECT_FRAME(encode_set_control_mode(4, ControlMode::kTorque), bytes(0x004, {0x09, 0x03}));
  EXPECT_FRAME(encode_set_control_mode(4, ControlMode::kPosition, 1), bytes(0x004, {0x89, 0x01}));
  // 73 = 0x49; mask 0x00000009 (types 0 and 3) little-endian.
  EXPECT_FRAME(encode_set_broadcast_policy(1, kBroadcastFeedback | kBroadcastStatus),
               bytes(0x001, {0x49, 0x09, 0x00, 0x00, 0x00}));
  EXPECT_FRAME(encode_set_broadcast_policy(1, 0x12345678),
               bytes(0x001, {0x49, 0x78, 0x56, 0x34, 0x12}));
  // 91 = 0x5B, then the host's protocol version 1.1.
  EXPECT_FRAME(encode_get_firmware_version(1), bytes(0x001, {0x5B, 0x01, 0x01}));
}

TEST(ProtocolGolden, PositionMove) {
  // 27 = 0x1B; pi/2 rad = 16384 icubdeg = 0x00004000; 0.5 rad/s = 500 mrad/s = 0x01F4.
  const CanFrame f = encode_position_move(5, M_PI / 2, 0.5);
  EXPECT_FRAME(f, bytes(0x005, {0x1B, 0x00, 0x40, 0x00, 0x00, 0xF4, 0x01}));
  Message m = decoded(f);
  EXPECT_EQ(m.kind, MessageKind::kPositionMove);
  EXPECT_EQ(m.source, kHostAddress);
  EXPECT_EQ(m.destination, 5);
  EXPECT_EQ(m.axis, 0);
  EXPECT_EQ(m.position_icubdeg, 16384);
  EXPECT_DOUBLE_EQ(m.position_rad, M_PI / 2);
  EXPECT_DOUBLE_EQ(m.velocity_radps, 0.5);
  // -10 deg = -1820.44 -> -1820 icubdeg = 0xFFFFF8E4; axis 1 sets bit 7 (0x9B); 0.0123 rad/s ->
  // 12.3 -> 12 = 0x000C.
  EXPECT_FRAME(encode_position_move(2, -10.0 * M_PI / 180.0, 0.0123, 1),
               bytes(0x002, {0x9B, 0xE4, 0xF8, 0xFF, 0xFF, 0x0C, 0x00}));
  m = decoded(bytes(0x002, {0x9B, 0xE4, 0xF8, 0xFF, 0xFF, 0x0C, 0x00}));
  EXPECT_EQ(m.axis, 1);
  EXPECT_EQ(m.position_icubdeg, -1820);
  EXPECT_DOUBLE_EQ(m.velocity_radps, 0.012);
  // The speed clamps to [1, 32767] bits: zero, negative and NaN send 1 mrad/s, 100 rad/s 32767.
  for (const double slow : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_FRAME(encode_position_move(1, 0.0, slow),
                 bytes(0x001, {0x1B, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00}))
        << slow;
  }
  EXPECT_FRAME(encode_position_move(1, 0.0, 100.0),
               bytes(0x001, {0x1B, 0x00, 0x00, 0x00, 0x00, 0xFF, 0x7F}));
  // Rejected: a DLC other than 7, a zero or negative speed.
  Message r;
  EXPECT_EQ(decode(bytes(0x005, {0x1B, 0x00, 0x40, 0x00, 0x00, 0xF4}), r), DecodeStatus::kWrongDlc);
  EXPECT_EQ(decode(bytes(0x005, {0x1B, 0x00, 0x40, 0x00, 0x00, 0xF4, 0x01, 0x00}), r),
            DecodeStatus::kWrongDlc);
  EXPECT_EQ(decode(bytes(0x005, {0x1B, 0x00, 0x40, 0x00, 0x00, 0x00, 0x00}), r),
            DecodeStatus::kOutOfRange);
  EXPECT_EQ(decode(bytes(0x005, {0x1B, 0x00, 0x40, 0x00, 0x00, 0xFF, 0xFF}), r),
            DecodeStatus::kOutOfRange);
}

TEST(ProtocolGolden, PollingRepliesFromABoard) {
  EXPECT_FRAME(encode_control_mode_reply(2, ControlMode::kTorque), bytes(0x020, {0x07, 0x03}));
  EXPECT_FRAME(encode_control_mode_reply(2, ControlMode::kHwFault), bytes(0x020, {0x07, 0xA0}));
  const FirmwareVersion v{0x0B, 3, 2, 17, 1, 0, true};
  EXPECT_FRAME(encode_firmware_version_reply(9, v),
               bytes(0x090, {0x5B, 0x0B, 0x03, 0x02, 0x11, 0x01, 0x00, 0x01}));
}

TEST(ProtocolGolden, PollingFramesDecode) {
  Message m = decoded(bytes(0x003, {0x81}));
  EXPECT_EQ(m.kind, MessageKind::kControllerRun);
  EXPECT_EQ(m.source, kHostAddress);
  EXPECT_EQ(m.destination, 3);
  EXPECT_EQ(m.axis, 1);
  m = decoded(bytes(0x004, {0x09, 0x03}));
  EXPECT_EQ(m.kind, MessageKind::kSetControlMode);
  EXPECT_EQ(m.control_mode, ControlMode::kTorque);
  m = decoded(bytes(0x002, {0x07}));
  EXPECT_EQ(m.kind, MessageKind::kGetControlMode);
  m = decoded(bytes(0x020, {0x07, 0x01}));
  EXPECT_EQ(m.kind, MessageKind::kControlModeReply);
  EXPECT_EQ(m.source, 2);
  EXPECT_EQ(m.destination, kHostAddress);
  EXPECT_EQ(m.control_mode, ControlMode::kPosition);
  m = decoded(bytes(0x001, {0x49, 0x78, 0x56, 0x34, 0x12}));
  EXPECT_EQ(m.kind, MessageKind::kSetBroadcastPolicy);
  EXPECT_EQ(m.broadcast_mask, 0x12345678u);
  m = decoded(bytes(0x001, {0x5B, 0x01, 0x00}));  // a 1.0 host's request still decodes
  EXPECT_EQ(m.kind, MessageKind::kGetFirmwareVersion);
  EXPECT_EQ(m.firmware.protocol_major, 1);
  EXPECT_EQ(m.firmware.protocol_minor, 0);
  m = decoded(encode_get_firmware_version(1));
  EXPECT_EQ(m.firmware.protocol_major, kProtocolMajor);
  EXPECT_EQ(m.firmware.protocol_minor, 1);
  m = decoded(bytes(0x090, {0x5B, 0x0B, 0x03, 0x02, 0x11, 0x01, 0x00, 0x01}));
  EXPECT_EQ(m.kind, MessageKind::kFirmwareVersionReply);
  EXPECT_EQ(m.firmware.board_type, 0x0B);
  EXPECT_EQ(m.firmware.major, 3);
  EXPECT_EQ(m.firmware.minor, 2);
  EXPECT_EQ(m.firmware.build, 17);
  EXPECT_EQ(m.firmware.protocol_major, 1);
  EXPECT_EQ(m.firmware.protocol_minor, 0);
  EXPECT_TRUE(m.firmware.protocol_compatible);
}

// ---------------------------------------------------------------------------------------------
// Torque setpoints (0x10F): four int16 LE words at 2 mN m per bit.

// The golden words at plus and minus each joint limit of the model: limit / 0.002 N m.
struct LimitGolden {
  double limit_Nm;
  std::uint8_t plus_lo, plus_hi, minus_lo, minus_hi;
};
constexpr LimitGolden kLimitGolden[] = {
    {55.5, 0x66, 0x6C, 0x9A, 0x93},  // +-27750 = 0x6C66 / 0x939A (hip pitch)
    {37.0, 0x44, 0x48, 0xBC, 0xB7},  // +-18500 = 0x4844 / 0xB7BC (torso, legs)
    {20.0, 0x10, 0x27, 0xF0, 0xD8},  // +-10000 = 0x2710 / 0xD8F0 (shoulder pitch, roll)
    {12.0, 0x70, 0x17, 0x90, 0xE8},  // +-6000 = 0x1770 / 0xE890 (shoulder yaw, elbow)
};

TEST(ProtocolGolden, SetpointsAtPlusAndMinusEveryJointLimit) {
  const model::Model& M = model::icub_model();
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double limit = M.torque_limit_Nm[j];
    const LimitGolden* g = nullptr;
    for (const LimitGolden& row : kLimitGolden)
      if (row.limit_Nm == limit) g = &row;
    ASSERT_NE(g, nullptr) << model::kJointNames[j] << ": no golden row for a " << limit
                          << " N m limit (add one to kLimitGolden)";
    const int word = j % 4;  // any word carries any joint: the topology decides
    for (const double sign : {1.0, -1.0}) {
      std::array<double, 4> tau{}, lim{};
      lim.fill(limit);
      tau[static_cast<std::size_t>(word)] = sign * limit;
      std::uint8_t sat = 0xFF;
      const CanFrame f = encode_torque_setpoints(tau, lim, &sat);
      CanFrame expected = bytes(0x10F, {0, 0, 0, 0, 0, 0, 0, 0});
      expected.data[static_cast<std::size_t>(2 * word)] = sign > 0 ? g->plus_lo : g->minus_lo;
      expected.data[static_cast<std::size_t>(2 * word + 1)] = sign > 0 ? g->plus_hi : g->minus_hi;
      EXPECT_FRAME(f, expected) << model::kJointNames[j] << " at " << sign * limit << " N m";
      EXPECT_EQ(sat, 0) << "exactly at the limit is not saturation";
      // Beyond the limit: the same word, flagged.
      tau[static_cast<std::size_t>(word)] = sign * (limit + 10.0);
      EXPECT_FRAME(encode_torque_setpoints(tau, lim, &sat), expected) << model::kJointNames[j];
      EXPECT_EQ(sat, 1u << word);
      const Message m = decoded(f);
      EXPECT_EQ(m.kind, MessageKind::kTorqueSetpoints);
      EXPECT_DOUBLE_EQ(m.setpoint_Nm[static_cast<std::size_t>(word)], sign * limit);
    }
  }
}

TEST(ProtocolGolden, SetpointRoundingAndNonFinite) {
  const std::array<double, 4> lim = {55.5, 37.0, 20.0, 12.0};
  std::uint8_t sat = 0;
  // 1.2345 N m -> 617.25 -> 617 = 0x0269; -0.001 -> -0.5 -> rounds to even 0; 0.003 -> 1.5 -> 2.
  EXPECT_FRAME(encode_torque_setpoints(
                   {1.2345, -0.001, 0.003, std::numeric_limits<double>::quiet_NaN()}, lim, &sat),
               bytes(0x10F, {0x69, 0x02, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(sat, 0x8) << "the NaN word is zero and flagged";
  // A limit above the word's range (65.534 N m) saturates at the word's range.
  EXPECT_FRAME(
      encode_torque_setpoints({100.0, -100.0, std::numeric_limits<double>::infinity(), 0.0},
                              {80.0, 80.0, 80.0, 80.0}, &sat),
      bytes(0x10F, {0xFF, 0x7F, 0x01, 0x80, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(sat, 0x7);
  // A limit between two bits: the word stays within it (55.5011 -> 27750, not 27751).
  bool s = false;
  EXPECT_EQ(torque_to_raw(60.0, 55.5011, s), 27750);
  EXPECT_TRUE(s);
  EXPECT_EQ(torque_to_raw(-1.0, -1.0, s), 0);  // a negative limit is invalid: zero
  EXPECT_TRUE(s);
}

// ---------------------------------------------------------------------------------------------
// Joint feedback and STATUS (class 1 from a board).

TEST(ProtocolGolden, JointFeedback) {
  // Board 3 -> ID 0x130. 1.0 N m = 500 = 0x01F4; -0.5 rad/s = -500 = 0xFE0C;
  // pi/2 rad = 16384 icubdeg = 0x00004000.
  const CanFrame f = encode_joint_feedback(3, 1.0, -0.5, M_PI / 2);
  EXPECT_FRAME(f, bytes(0x130, {0xF4, 0x01, 0x0C, 0xFE, 0x00, 0x40, 0x00, 0x00}));
  const Message m = decoded(f);
  EXPECT_EQ(m.kind, MessageKind::kJointFeedback);
  EXPECT_EQ(m.source, 3);
  EXPECT_DOUBLE_EQ(m.torque_Nm, 1.0);
  EXPECT_DOUBLE_EQ(m.velocity_radps, -0.5);
  EXPECT_EQ(m.position_icubdeg, 16384);
  EXPECT_DOUBLE_EQ(m.position_rad, M_PI / 2);
  // -2 turns = -131072 icubdeg = 0xFFFE0000; torque and velocity clamp at the words' ends.
  EXPECT_FRAME(encode_joint_feedback(4, 99.0, -99.0, -4 * M_PI),
               bytes(0x140, {0xFF, 0x7F, 0x00, 0x80, 0x00, 0x00, 0xFE, 0xFF}));
}

TEST(ProtocolGolden, JointStatus) {
  // Board 3 -> ID 0x133: torque mode, encoder ok, PWM 256 = 0x0100, OverCurrent | SetpointExpired
  // = 0x4010.
  const CanFrame f = encode_joint_status(3, ControlMode::kTorque, 0, 256,
                                         kJointFaultOverCurrent | kJointFaultSetpointExpired);
  EXPECT_FRAME(f, bytes(0x133, {0x03, 0x00, 0x00, 0x01, 0x10, 0x40, 0x00, 0x00}));
  const Message m = decoded(f);
  EXPECT_EQ(m.kind, MessageKind::kJointStatus);
  EXPECT_EQ(m.control_mode, ControlMode::kTorque);
  EXPECT_EQ(m.pwm, 256);
  EXPECT_EQ(m.fault_word, 0x4010u);
  EXPECT_FRAME(encode_joint_status(1, ControlMode::kHwFault, 2, -1, kJointFaultI2tFailure),
               bytes(0x113, {0xA0, 0x02, 0xFF, 0xFF, 0x00, 0x00, 0x40, 0x00}));
}

// ---------------------------------------------------------------------------------------------
// Strain (F/T) boards, class 3.

TEST(ProtocolGolden, FtForceAndTorque) {
  // Board 13, full scale 1000 N: 100 N -> 0x8000 + 3276.8 -> 36045 = 0x8CCD;
  // -50 N -> 32768 - 1638.4 -> 31130 = 0x799A; 0 -> 0x8000.
  const CanFrame f = encode_ft(13, false, {100.0, -50.0, 0.0}, 1000.0);
  EXPECT_FRAME(f, bytes(0x3DA, {0xCD, 0x8C, 0x9A, 0x79, 0x00, 0x80, 0x00}));
  Message m = decoded(f);
  EXPECT_EQ(m.kind, MessageKind::kFtForce);
  EXPECT_EQ(m.source, 13);
  EXPECT_NEAR(ft_from_raw(m.ft_raw[0], 1000.0), 100.0, 1000.0 / 65536.0);
  EXPECT_NEAR(m.ft_fraction[1], -0.05, 1.0 / 65536.0);
  EXPECT_TRUE(m.ft_has_saturation);
  EXPECT_EQ(m.ft_saturation, 0);
  // Torque frame, full scale 20 N m: 25 N m saturates at 0xFFFF, -25 at 0x0000, 1 N m ->
  // 32768 + 1638.4 -> 34406 = 0x8666; the 7th byte flags channels 0 and 1.
  const CanFrame t = encode_ft(13, true, {25.0, -25.0, 1.0}, 20.0);
  EXPECT_FRAME(t, bytes(0x3DB, {0xFF, 0xFF, 0x00, 0x00, 0x66, 0x86, 0x03}));
  m = decoded(t);
  EXPECT_EQ(m.kind, MessageKind::kFtTorque);
  EXPECT_EQ(m.ft_saturation, 0x3);
  // Without the optional byte: 6 bytes, no flags.
  m = decoded(encode_ft(12, false, {0.0, 0.0, 0.0}, 1000.0, false));
  EXPECT_FALSE(m.ft_has_saturation);
  EXPECT_EQ(m.ft_raw[2], 0x8000);
}

// ---------------------------------------------------------------------------------------------
// Inertial board, class 5.

TEST(ProtocolGolden, Imu) {
  // Board 14. Identity quaternion: w = 16384 = 0x4000 (Q14).
  EXPECT_FRAME(encode_imu_quaternion(14, {1.0, 0.0, 0.0, 0.0}),
               bytes(0x5E4, {0x00, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
  // 90 deg about z: w = z = 0.70711 -> 11585.2 -> 11585 = 0x2D41.
  const CanFrame q = encode_imu_quaternion(14, {M_SQRT1_2, 0.0, 0.0, M_SQRT1_2});
  EXPECT_FRAME(q, bytes(0x5E4, {0x41, 0x2D, 0x00, 0x00, 0x00, 0x00, 0x41, 0x2D}));
  Message m = decoded(q);
  EXPECT_EQ(m.kind, MessageKind::kImuQuaternion);
  EXPECT_NEAR(m.imu[0], M_SQRT1_2, 1e-4);
  // Gyro: 2000 deg/s full scale, 0.1 rad/s -> 93.87 -> 94 = 0x5E; -1 rad/s -> -938.7 -> -939 =
  // 0xFC55.
  EXPECT_FRAME(encode_imu_vector(14, false, {0.1, -1.0, 0.0}),
               bytes(0x5E0, {0x5E, 0x00, 0x55, 0xFC, 0x00, 0x00}));
  // Accelerometer: +-16 g, g = 2048 = 0x0800.
  const CanFrame a = encode_imu_vector(14, true, {0.0, 0.0, 9.80665});
  EXPECT_FRAME(a, bytes(0x5E1, {0x00, 0x00, 0x00, 0x00, 0x00, 0x08}));
  m = decoded(a);
  EXPECT_EQ(m.kind, MessageKind::kImuAccelerometer);
  EXPECT_DOUBLE_EQ(m.imu[2], 9.80665);
}

// ---------------------------------------------------------------------------------------------
// Round trips: encode(x) decodes to x within half a bit, or to the clamp.

TEST(ProtocolRoundTrip, RandomValuesWithinHalfABit) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20000; ++k) {
    const double tau = 70.0 * u(rng), lim = 1.0 + 60.0 * std::abs(u(rng));
    std::array<double, 4> t{}, l{};
    t.fill(tau);
    l.fill(lim);
    const Message s = decoded(encode_torque_setpoints(t, l));
    const double expect = std::clamp(tau, -lim, lim);
    ASSERT_LE(std::abs(s.setpoint_Nm[0] - expect), kTorqueNmPerBit) << tau << " " << lim;
    ASSERT_LE(std::abs(s.setpoint_Nm[0]), lim) << "never above the limit";

    const double tq = 60.0 * u(rng), v = 30.0 * u(rng), p = 100.0 * u(rng);
    const Message fb = decoded(encode_joint_feedback(5, tq, v, p));
    ASSERT_NEAR(fb.torque_Nm, tq, 0.5 * kTorqueNmPerBit + 1e-12);
    ASSERT_NEAR(fb.velocity_radps, v, 0.5 * kVelocityRadpsPerBit + 1e-12);
    ASSERT_NEAR(fb.position_rad, p, 0.5 * kIcubDegRad + 1e-12);

    const double fs = 10.0 + 2000.0 * std::abs(u(rng));
    const std::array<double, 3> w = {fs * u(rng), fs * u(rng), fs * u(rng)};
    const Message ft = decoded(encode_ft(7, k % 2 == 1, w, fs));
    for (int c = 0; c < 3; ++c) {
      const auto i = static_cast<std::size_t>(c);
      // The top code is 0x7FFF / 0x8000 of full scale: values above it clamp (flagged).
      const double top = fs * 32767.0 / 32768.0;
      ASSERT_NEAR(ft_from_raw(ft.ft_raw[i], fs), std::min(w[i], top), 0.5 * fs / 32768.0 + 1e-9);
      ASSERT_EQ((ft.ft_saturation >> c) & 1u, w[i] > top + 0.5 * fs / 32768.0 ? 1u : 0u);
    }

    std::array<double, 4> q = {u(rng), u(rng), u(rng), u(rng)};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n < 1e-3) continue;
    for (double& c : q) c /= n;
    const Message qm = decoded(encode_imu_quaternion(2, q));
    for (int c = 0; c < 4; ++c)
      ASSERT_NEAR(qm.imu[static_cast<std::size_t>(c)], q[static_cast<std::size_t>(c)],
                  0.5 * kQuaternionPerBit + 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Rejections: every wrong DLC of every known message, unknown classes and types, out-of-range
// fields; counted by status.

TEST(ProtocolRejects, WrongDlcForEveryKnownMessage) {
  struct Known {
    CanFrame frame;
    std::vector<int> good_dlcs;
  };
  const std::vector<Known> known = {
      {encode_motor_command(MotorCommand::kControllerRun, 1), {1}},
      {encode_motor_command(MotorCommand::kControllerIdle, 1), {1}},
      {encode_motor_command(MotorCommand::kEnablePwmPad, 1), {1}},
      {encode_motor_command(MotorCommand::kDisablePwmPad, 1), {1}},
      {encode_motor_command(MotorCommand::kGetControlMode, 1), {1, 2}},  // request / reply
      {encode_set_control_mode(1, ControlMode::kIdle), {2}},
      {encode_set_broadcast_policy(1, 0), {5}},
      {encode_get_firmware_version(1), {3, 8}},  // request / reply
      {encode_position_move(1, 0.1, 0.2), {7}},
      {encode_torque_setpoints({}, {}), {8}},
      {encode_joint_feedback(1, 0, 0, 0), {8}},
      {encode_joint_status(1, ControlMode::kIdle, 0, 0, 0), {8}},
      {encode_ft(1, false, {}, 1.0), {6, 7}},
      {encode_ft(1, true, {}, 1.0), {6, 7}},
      {encode_imu_quaternion(1, {1, 0, 0, 0}), {8}},
      {encode_imu_vector(1, false, {}), {6}},
      {encode_imu_vector(1, true, {}), {6}},
  };
  DecodeCounters counters;
  int wrong = 0;
  for (const Known& k : known) {
    for (int dlc = 0; dlc <= 8; ++dlc) {
      CanFrame f = k.frame;
      f.dlc = static_cast<std::uint8_t>(dlc);
      Message m;
      const DecodeStatus s = decode(f, m, counters);
      const bool good = std::find(k.good_dlcs.begin(), k.good_dlcs.end(), dlc) != k.good_dlcs.end();
      if (good) {
        // Zero bytes past the original DLC are still a valid message of that length.
        EXPECT_NE(s, DecodeStatus::kWrongDlc) << hex(f);
      } else {
        ++wrong;
        EXPECT_EQ(s, DecodeStatus::kWrongDlc) << hex(f);
      }
    }
  }
  EXPECT_EQ(counters.by_status[static_cast<int>(DecodeStatus::kWrongDlc)],
            static_cast<std::uint64_t>(wrong));
  EXPECT_EQ(counters.total(), known.size() * 9);
}

TEST(ProtocolRejects, UnknownClassesTypesAndCommands) {
  DecodeCounters c;
  Message m;
  // Classes 2 (polling analog), 4, 6 and 7 (bootloader) are not part of version 1.
  for (const int cls : {2, 4, 6, 7}) {
    EXPECT_EQ(decode(bytes(static_cast<std::uint16_t>(cls << 8 | 0x10), {0, 0}), m, c),
              DecodeStatus::kUnknownClass);
  }
  // Periodic types outside the table of each class.
  for (const int type : {1, 2, 4, 5, 14})
    EXPECT_EQ(
        decode(bytes(static_cast<std::uint16_t>(0x130 | type), {0, 0, 0, 0, 0, 0, 0, 0}), m, c),
        DecodeStatus::kUnknownType);
  EXPECT_EQ(decode(bytes(0x3D0, {0, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kUnknownType);
  EXPECT_EQ(decode(bytes(0x5E2, {0, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kUnknownType);
  // Polling commands this version does not define (44/45 torque by polling, 0, 127; 27 is
  // POSITION_MOVE since 1.1).
  for (const int cmd : {0, 3, 44, 45, 127})
    EXPECT_EQ(decode(bytes(0x003, {cmd}), m, c), DecodeStatus::kUnknownType);
  EXPECT_EQ(decode(bytes(0x003, {}), m, c), DecodeStatus::kWrongDlc);  // no command byte
  // Not a classical 11-bit frame.
  CanFrame big = bytes(0x800, {1});
  EXPECT_EQ(decode(big, m, c), DecodeStatus::kUnsupportedFrame);
  big = bytes(0x003, {1});
  big.dlc = 9;
  EXPECT_EQ(decode(big, m, c), DecodeStatus::kUnsupportedFrame);
  EXPECT_EQ(c.by_status[static_cast<int>(DecodeStatus::kUnknownClass)], 4u);
  EXPECT_EQ(c.by_status[static_cast<int>(DecodeStatus::kUnknownType)], 12u);
  EXPECT_EQ(c.by_status[static_cast<int>(DecodeStatus::kUnsupportedFrame)], 2u);
  EXPECT_EQ(c.rejected(), c.total());
}

TEST(ProtocolRejects, OutOfRangeFields) {
  DecodeCounters c;
  Message m;
  EXPECT_EQ(decode(bytes(0x004, {0x09, 0x55}), m, c), DecodeStatus::kOutOfRange);  // mode
  EXPECT_EQ(decode(bytes(0x020, {0x07, 0x04}), m, c), DecodeStatus::kOutOfRange);  // reply mode
  EXPECT_EQ(decode(bytes(0x133, {0x07, 0, 0, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kOutOfRange);
  EXPECT_EQ(decode(bytes(0x090, {0x5B, 0, 0, 0, 0, 1, 0, 2}), m, c), DecodeStatus::kOutOfRange);
  // Setpoints from anyone but the host.
  EXPECT_EQ(decode(bytes(0x13F, {0, 0, 0, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kOutOfRange);
  // F/T saturation byte with bits beyond the three channels.
  EXPECT_EQ(decode(bytes(0x3DA, {0, 0x80, 0, 0x80, 0, 0x80, 0x08}), m, c),
            DecodeStatus::kOutOfRange);
  // Quaternions far from unit norm: zero, and 1.2 (19661 = 0x4CCD in w).
  EXPECT_EQ(decode(bytes(0x5E4, {0, 0, 0, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kOutOfRange);
  EXPECT_EQ(decode(bytes(0x5E4, {0xCD, 0x4C, 0, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kOutOfRange);
  // POSITION_MOVE with speed 0 and -1 (0xFFFF).
  EXPECT_EQ(decode(bytes(0x003, {0x1B, 1, 0, 0, 0, 0, 0}), m, c), DecodeStatus::kOutOfRange);
  EXPECT_EQ(decode(bytes(0x003, {0x1B, 1, 0, 0, 0, 0xFF, 0xFF}), m, c), DecodeStatus::kOutOfRange);
  EXPECT_EQ(c.by_status[static_cast<int>(DecodeStatus::kOutOfRange)], 10u);
}

TEST(ProtocolRejects, EveryByteStringIsHandled) {
  // All identifiers x DLCs with pseudo-random payloads: decode returns a status, never reads
  // past the DLC (the bytes beyond are poisoned and must not change the result).
  std::mt19937 rng(3);
  DecodeCounters c;
  for (std::uint16_t id = 0; id <= kMaxStandardId; ++id) {
    for (int dlc = 0; dlc <= 8; ++dlc) {
      CanFrame f;
      f.id = id;
      f.dlc = static_cast<std::uint8_t>(dlc);
      for (auto& byte : f.data) byte = static_cast<std::uint8_t>(rng());
      Message a, b;
      const DecodeStatus sa = decode(f, a, c);
      for (int k = dlc; k < 8; ++k) f.data[static_cast<std::size_t>(k)] ^= 0xFF;
      const DecodeStatus sb = decode(f, b);
      ASSERT_EQ(sa, sb) << hex(f);
      if (sa == DecodeStatus::kOk) {
        ASSERT_EQ(a.kind, b.kind);
      }
    }
  }
  EXPECT_EQ(c.total(), 2048u * 9u);
  EXPECT_GT(c.by_status[0], 0u);
}

TEST(ProtocolRealTime, NoHeapInEncodeOrDecode) {
  std::vector<CanFrame> frames;
  for (int b = 1; b <= 4; ++b) {
    frames.push_back(encode_joint_feedback(static_cast<std::uint8_t>(b), 1.0, 2.0, 3.0));
    frames.push_back(
        encode_joint_status(static_cast<std::uint8_t>(b), ControlMode::kTorque, 0, 0, 0));
  }
  frames.push_back(encode_ft(13, false, {1, 2, 3}, 1000.0));
  frames.push_back(encode_imu_quaternion(14, {1, 0, 0, 0}));
  DecodeCounters c;
  Message m;
  std::size_t n = 0, ok = 0;
  {
    const testing::AllocationGuard guard;
    for (int k = 0; k < 1000; ++k) {
      for (const CanFrame& f : frames) ok += decode(f, m, c) == DecodeStatus::kOk;
      const CanFrame s = encode_torque_setpoints({1.0 * k, 2.0, 3.0, 4.0}, {37, 37, 37, 37});
      ok += decode(s, m, c) == DecodeStatus::kOk;
    }
    n = guard.count();
  }
  EXPECT_EQ(c.rejected(), 0u);
  EXPECT_EQ(ok, 1000 * (frames.size() + 1));
  if (!testing::kAllocationCountingAvailable) {
    GTEST_SKIP() << "no malloc counting under ASan";
  }
  EXPECT_EQ(n, 0u);
}

}  // namespace
}  // namespace icub::firmware_if
