// hil/sil/virtual_boards.hpp, the joint board's position mode and the crane start-up's hand-over:
// POSITION_MOVE's reference profile (ends on the target, peak speed = the given speed), ignored
// outside position mode; the PID's integral against a gravity load on a one-joint pendulum (the
// PD's steady error without it); torque setpoints stored in position mode and applied at once on
// the switch to torque mode, a stale one expiring there; the parameters' validation.
#include "hil/sil/virtual_boards.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "firmware_if/protocol.hpp"
#include "firmware_if/virtual_bus.hpp"

namespace icub::hil {
namespace {

using firmware_if::BoardConfig;
using firmware_if::CanFrame;
using firmware_if::ControlMode;
using firmware_if::MotorCommand;
using firmware_if::VirtualBus;
using firmware_if::VirtualBusPort;

constexpr double kRateHz = 1000.0;
constexpr double kPeriod = 1.0 / kRateHz;
constexpr double kLimitNm = 55.5;

// One joint board (address 1, l_hip_pitch) and the host on a virtual bus; the host's frames of
// a period reach the board at the period's end, as in the SIL loops.
struct OneBoard {
  firmware_if::VirtualBus bus;
  firmware_if::VirtualBusPort host{bus, "host"};
  firmware_if::VirtualBusPort port{bus, "board"};
  firmware_if::BoardConfig config = [] {
    firmware_if::BoardConfig c;
    c.address = 1;
    c.name = "l_hip_pitch";
    c.joint.joint = 11;
    return c;
  }();
  VirtualJointBoard board;
  std::int64_t tick = 0;
  // A one-joint pendulum the board drives: inertia, URDF-like damping, gravity load m g l sin q.
  double q = 0.0, qdot = 0.0;
  double inertia = 0.5, damping = 1.0, load_Nm = 0.0;

  explicit OneBoard(const VirtualBoardParams& params = {})
      : board(config, port, kRateHz, kLimitNm, params) {}

  double now() const { return static_cast<double>(tick) * kPeriod; }
  void send(const CanFrame& f) { EXPECT_EQ(host.send({&f, 1}), 1); }
  // One period: the board samples, the host's frames arrive, the joint moves under the board's
  // torque (semi-implicit Euler at 4 sub-steps), the board takes what arrived.
  void period() {
    board.send(now(), q, qdot, 0.0);
    const double tau = board.control(q, qdot);
    for (int k = 0; k < 4; ++k) {
      const double dt = kPeriod / 4;
      qdot += dt * (tau - damping * qdot - load_Nm * std::sin(q)) / inertia;
      q += dt * qdot;
    }
    ++tick;
    bus.advance_to(tick * 1000000);
    board.receive(now());
  }
  void start(ControlMode mode) {
    send(firmware_if::encode_set_control_mode(1, mode));
    send(firmware_if::encode_motor_command(MotorCommand::kEnablePwmPad, 1));
    send(firmware_if::encode_motor_command(MotorCommand::kControllerRun, 1));
    period();
  }
  void setpoint(double tau_Nm) {
    send(firmware_if::encode_torque_setpoints({tau_Nm, 0.0, 0.0, 0.0},
                                              {kLimitNm, kLimitNm, kLimitNm, kLimitNm}));
  }
};

TEST(VirtualJointBoard, PositionMoveReachesTheTargetAtTheGivenPeakSpeed) {
  OneBoard b;
  b.q = 0.1;
  b.start(ControlMode::kPosition);
  ASSERT_TRUE(b.board.running());
  EXPECT_DOUBLE_EQ(b.board.position_reference_rad(), 0.1) << "holds where it started";
  const double target = 0.6, speed = 0.25;
  b.send(firmware_if::encode_position_move(1, target, speed));
  b.period();
  ASSERT_TRUE(b.board.moving());
  const double sent = firmware_if::kIcubDegRad * std::nearbyint(target / firmware_if::kIcubDegRad);
  // Minimum jerk: duration 1.875 |delta| / speed.
  const double duration = 1.875 * (sent - 0.1) / speed;
  double peak = 0.0, last = b.board.position_reference_rad();
  int periods = 0;
  while (b.board.moving() && periods < 10000) {
    b.period();
    ++periods;
    const double r = b.board.position_reference_rad();
    EXPECT_GE(r, last) << "monotonic";
    peak = std::max(peak, b.board.position_reference_rate_radps());
    last = r;
  }
  EXPECT_NEAR(periods * kPeriod, duration, 1.5 * kPeriod);
  EXPECT_DOUBLE_EQ(b.board.position_reference_rad(), sent);
  EXPECT_LE(peak, speed + 1e-12);
  EXPECT_GT(peak, speed * 0.999) << "the peak reached";
  for (int k = 0; k < 3000; ++k) b.period();
  EXPECT_NEAR(b.q, sent, 1e-3) << "the joint follows (no load)";
}

TEST(VirtualJointBoard, PositionMoveIsIgnoredOutsidePositionModeAndWhenNotRunning) {
  OneBoard torque;
  torque.start(ControlMode::kTorque);
  torque.send(firmware_if::encode_position_move(1, 0.5, 1.0));
  torque.period();
  EXPECT_FALSE(torque.board.moving());
  EXPECT_EQ(torque.board.position_reference_rad(), 0.0);

  OneBoard idle;  // position mode, never run
  idle.send(firmware_if::encode_set_control_mode(1, ControlMode::kPosition));
  idle.period();
  idle.send(firmware_if::encode_position_move(1, 0.5, 1.0));
  idle.period();
  EXPECT_FALSE(idle.board.moving());
  EXPECT_EQ(idle.board.position_reference_rad(), 0.0);
}

TEST(VirtualJointBoard, TheIntegralRemovesTheGravitySag) {
  // A 4 N m gravity load near q = 0.3: the PD alone sags by about load / kp.
  auto hold = [](const VirtualBoardParams& p) {
    OneBoard b(p);
    b.q = 0.3;
    b.load_Nm = 4.0 / std::sin(0.3);
    b.start(ControlMode::kPosition);
    for (int k = 0; k < 8000; ++k) b.period();
    EXPECT_LT(std::abs(b.qdot), 1e-3) << "at rest";
    return std::pair{0.3 - b.q, b.board.position_integral_Nm()};
  };
  VirtualBoardParams pd;
  const auto [sag_pd, integral_pd] = hold(pd);
  EXPECT_NEAR(sag_pd, 4.0 / pd.position_kp_Nmprad, 0.2 * 4.0 / pd.position_kp_Nmprad);
  EXPECT_EQ(integral_pd, 0.0);
  VirtualBoardParams pid;
  pid.position_ki_Nmpradps = kCranePositionKi_Nmpradps;
  pid.position_integral_limit_Nm = kCranePositionIntegralLimit_Nm;
  const auto [sag_pid, integral_pid] = hold(pid);
  std::printf("[virtual-boards] 4 N m load: PD sag %.3f deg, PID %.4f deg (integral %.2f N m)\n",
              sag_pd * 180.0 / std::numbers::pi, sag_pid * 180.0 / std::numbers::pi, integral_pid);
  EXPECT_LT(std::abs(sag_pid) * 180.0 / std::numbers::pi, 0.05);
  EXPECT_NEAR(integral_pid, 4.0, 0.05) << "the integral carries the load";
  // Its limit caps it: the sag comes back beyond it.
  pid.position_integral_limit_Nm = 1.0;
  const auto [sag_capped, integral_capped] = hold(pid);
  EXPECT_DOUBLE_EQ(integral_capped, 1.0);
  EXPECT_NEAR(sag_capped, 3.0 / pid.position_kp_Nmprad, 0.2 * 3.0 / pid.position_kp_Nmprad);
}

TEST(VirtualJointBoard, TheIntegralResetsOnAModeChange) {
  VirtualBoardParams pid;
  pid.position_ki_Nmpradps = kCranePositionKi_Nmpradps;
  pid.position_integral_limit_Nm = kCranePositionIntegralLimit_Nm;
  OneBoard b(pid);
  b.load_Nm = 5.0;
  b.q = 0.5;
  b.start(ControlMode::kPosition);
  for (int k = 0; k < 500; ++k) b.period();
  ASSERT_GT(b.board.position_integral_Nm(), 0.5);
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kTorque));
  b.period();
  EXPECT_EQ(b.board.position_integral_Nm(), 0.0);
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kPosition));
  b.period();
  EXPECT_EQ(b.board.position_integral_Nm(), 0.0);
  EXPECT_NEAR(b.board.position_reference_rad(), b.q, 0.01) << "holds where it is now";
}

TEST(VirtualJointBoard, SetpointsInPositionModeAreStoredThenAppliedAtTheSwitch) {
  OneBoard b;
  b.start(ControlMode::kPosition);
  b.setpoint(7.5);
  b.period();
  EXPECT_EQ(b.board.setpoints_stored(), 1u);
  EXPECT_EQ(b.board.setpoints_received(), 0u) << "not applied";
  EXPECT_DOUBLE_EQ(b.board.last_setpoint_s(), b.now());
  const double pd = b.board.torque_Nm(b.q + 0.01, 0.0);
  EXPECT_NEAR(pd, -0.01 * VirtualBoardParams{}.position_kp_Nmprad, 1e-12) << "position mode";
  // The host's order: setpoint, then the mode change in the next period.
  b.setpoint(7.5);
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kTorque));
  b.period();
  EXPECT_EQ(b.board.mode(), ControlMode::kTorque);
  EXPECT_NEAR(b.board.torque_Nm(b.q, b.qdot), 7.5, firmware_if::kTorqueNmPerBit);
  EXPECT_EQ(b.board.fault_word(), 0u);
  // The stored setpoint alone (no new one with the switch) also carries over.
  OneBoard c;
  c.start(ControlMode::kPosition);
  c.setpoint(-3.0);
  c.period();
  c.send(firmware_if::encode_set_control_mode(1, ControlMode::kTorque));
  c.period();
  EXPECT_NEAR(c.board.torque_Nm(c.q, c.qdot), -3.0, firmware_if::kTorqueNmPerBit);
  EXPECT_EQ(c.board.fault_word(), 0u);
}

TEST(VirtualJointBoard, AStaleStoredSetpointExpiresAtTheSwitch) {
  OneBoard b;
  b.start(ControlMode::kPosition);
  b.setpoint(2.0);
  b.period();
  const double stored_at = b.now();
  const double watchdog = b.config.joint.watchdog_s;
  while (b.now() - stored_at < watchdog + 5 * kPeriod) b.period();
  EXPECT_EQ(b.board.fault_word(), 0u) << "no watchdog in position mode";
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kTorque));
  b.period();
  EXPECT_EQ(b.board.fault_word(), firmware_if::kJointFaultSetpointExpired);
  const double qdot = 0.4;
  EXPECT_DOUBLE_EQ(b.board.torque_Nm(0.0, qdot), -VirtualBoardParams{}.damping_Nmsprad * qdot)
      << "the safe state";
}

TEST(VirtualJointBoard, BadPositionGainsAreRefusedByName) {
  firmware_if::VirtualBus bus;
  firmware_if::VirtualBusPort port(bus, "board");
  firmware_if::BoardConfig c;
  c.address = 1;
  VirtualBoardParams p;
  p.position_ki_Nmpradps = -1.0;
  try {
    VirtualJointBoard b(c, port, kRateHz, kLimitNm, p);
    FAIL() << "accepted a negative ki";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("position_ki_Nmpradps"), std::string::npos) << e.what();
  }
  p.position_ki_Nmpradps = 1.0;
  p.position_integral_limit_Nm = std::nan("");
  EXPECT_THROW(VirtualJointBoard(c, port, kRateHz, kLimitNm, p), std::invalid_argument);
}

}  // namespace
}  // namespace icub::hil
