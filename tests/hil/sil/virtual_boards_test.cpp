// hil/sil/virtual_boards.hpp, the joint board's position mode and the crane start-up's hand-over:
// POSITION_MOVE's reference profile (ends on the target, peak speed = the given speed), ignored
// outside position mode; the PID's integral against a gravity load on a one-joint pendulum (the
// PD's steady error without it), capped at its limit and at the joint's torque limit; torque
// setpoints stored in position mode and applied at once on the switch to torque mode, a stale one
// expiring there; the setpoint watchdog's position hold at the angle at expiry (SetpointExpired
// in STATUS, kept until CONTROLLER_IDLE) and the bumpless switch from torque to position mode
// (the host's or the watchdog's: the integral starts at the held setpoint, no sag); the
// parameters' validation.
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

  explicit OneBoard(const VirtualBoardParams& params = {}, double limit_Nm = kLimitNm)
      : board(config, port, kRateHz, limit_Nm, params) {}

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
    for (int k = 0; k < 20000; ++k) b.period();  // 8 times kp / ki
    EXPECT_LT(std::abs(b.qdot), 1e-3) << "at rest";
    return std::pair{0.3 - b.q, b.board.position_integral_Nm()};
  };
  VirtualBoardParams pd;
  pd.position_ki_Nmpradps = 0.0;
  const auto [sag_pd, integral_pd] = hold(pd);
  EXPECT_NEAR(sag_pd, 4.0 / pd.position_kp_Nmprad, 0.2 * 4.0 / pd.position_kp_Nmprad);
  EXPECT_EQ(integral_pd, 0.0);
  VirtualBoardParams pid;  // the default gains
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

TEST(VirtualJointBoard, TheIntegralIsCappedAtTheJointsTorqueLimit) {
  // An arm joint (12 N m) against a 20 N m load: the integral stops at 12, not at 35.
  OneBoard b({}, 12.0);
  b.q = 0.5;
  b.load_Nm = 20.0 / std::sin(0.5);
  b.start(ControlMode::kPosition);
  for (int k = 0; k < 3000; ++k) b.period();
  EXPECT_DOUBLE_EQ(b.board.position_integral_Nm(), 12.0);
}

TEST(VirtualJointBoard, TheDefaultGainsAreTheOneSet) {
  const VirtualBoardParams p;
  EXPECT_EQ(p.position_kp_Nmprad, kPositionKp_Nmprad);
  EXPECT_EQ(p.position_kd_Nmsprad, kPositionKd_Nmsprad);
  EXPECT_EQ(p.position_ki_Nmpradps, kPositionKi_Nmpradps);
  EXPECT_EQ(p.position_integral_limit_Nm, kPositionIntegralLimit_Nm);
  EXPECT_EQ(kPositionKp_Nmprad, 500.0);
  EXPECT_EQ(kPositionKd_Nmsprad, 20.0);
  EXPECT_EQ(kPositionKi_Nmpradps, 200.0);
  EXPECT_LT(kPositionIntegralLimit_Nm, 37.0) << "below the legs' torque limit";
}

TEST(VirtualJointBoard, TheIntegralResetsOnAModeChange) {
  OneBoard b;
  b.load_Nm = 5.0;
  b.q = 0.5;
  b.start(ControlMode::kPosition);
  for (int k = 0; k < 1000; ++k) b.period();
  ASSERT_GT(b.board.position_integral_Nm(), 0.5);
  b.setpoint(0.0);  // a fresh setpoint with the switch (the host's order): no watchdog expiry
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kTorque));
  b.period();
  EXPECT_EQ(b.board.position_integral_Nm(), 0.0);
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kPosition));
  b.period();
  EXPECT_EQ(b.board.fault_word(), 0u);
  EXPECT_EQ(b.board.position_integral_Nm(), 0.0) << "bumpless from a zero setpoint";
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
  EXPECT_EQ(b.board.mode(), ControlMode::kPosition) << "the safe state: the position hold";
  EXPECT_NEAR(b.board.position_integral_Nm(), 2.0, firmware_if::kTorqueNmPerBit)
      << "from the setpoint torque mode held";
}

// The host's frames from the board (STATUS), decoded: the last STATUS's mode and fault word.
struct LastStatus {
  bool seen = false;
  ControlMode mode = ControlMode::kIdle;
  std::uint32_t fault_word = 0;
};
void read_status(OneBoard& b, LastStatus& s) {
  CanFrame rx[16];
  for (int n; (n = b.host.receive(rx)) > 0;) {
    for (int i = 0; i < n; ++i) {
      firmware_if::Message m;
      if (firmware_if::decode(rx[i], m) == firmware_if::DecodeStatus::kOk &&
          m.kind == firmware_if::MessageKind::kJointStatus) {
        s = {true, m.control_mode, m.fault_word};
      }
    }
  }
}

// A pendulum held in torque mode by setpoints that carry its 8 N m gravity load at q = 0.4.
OneBoard& held_in_torque_mode(OneBoard& b) {
  b.q = 0.4;
  b.load_Nm = 8.0 / std::sin(0.4);
  b.send(firmware_if::encode_set_broadcast_policy(1, firmware_if::kBroadcastStatus));
  b.start(ControlMode::kTorque);
  for (int k = 0; k < 50; ++k) {
    b.setpoint(b.load_Nm * std::sin(b.q) + 20.0 * (0.4 - b.q) - 2.0 * b.qdot);
    b.period();
  }
  return b;
}

TEST(VirtualJointBoard, WatchdogExpiryHoldsTheAngleAtExpiryBumplesslyAndReportsIt) {
  OneBoard b;
  held_in_torque_mode(b);
  ASSERT_EQ(b.board.fault_word(), 0u);
  const double last_setpoint = b.board.setpoint_Nm();
  const double stop = b.now();
  double expired_at = -1.0, q_at_expiry = 0.0;
  for (int k = 0; k < 40 && expired_at < 0.0; ++k) {
    const double q_before = b.q;  // the board's last sample before this period's receive
    b.period();
    if (b.board.fault_word() != 0) {
      expired_at = b.now();
      q_at_expiry = q_before;
    }
  }
  ASSERT_GT(expired_at, 0.0);
  EXPECT_NEAR(expired_at - stop, b.config.joint.watchdog_s + kPeriod, 1e-9);
  EXPECT_EQ(b.board.fault_word(), firmware_if::kJointFaultSetpointExpired);
  EXPECT_EQ(b.board.mode(), ControlMode::kPosition);
  EXPECT_TRUE(b.board.running());
  EXPECT_DOUBLE_EQ(b.board.position_reference_rad(), q_at_expiry) << "the angle at expiry";
  EXPECT_FALSE(b.board.moving());
  EXPECT_DOUBLE_EQ(b.board.position_integral_Nm(), last_setpoint) << "bumpless";
  // The position mode's gains: kp (r - q) - kd qdot + I.
  const double r = b.board.position_reference_rad();
  EXPECT_NEAR(b.board.torque_Nm(r - 0.01, 0.1),
              kPositionKp_Nmprad * 0.01 - kPositionKd_Nmsprad * 0.1 + last_setpoint, 1e-9);
  // The hold carries the load at once: no sag beyond a few hundredths of a degree.
  double worst = 0.0;
  LastStatus st;
  for (int k = 0; k < 3000; ++k) {
    b.period();
    worst = std::max(worst, std::abs(b.q - q_at_expiry));
    read_status(b, st);
  }
  std::printf("[virtual-boards] watchdog hold of an 8 N m load: %.4f deg off at worst in 3 s\n",
              worst * 180.0 / std::numbers::pi);
  EXPECT_LT(worst, 0.1 * 8.0 / kPositionKp_Nmprad) << "a tenth of the sag without the integral";
  // The host sees it: STATUS in position mode with SetpointExpired.
  ASSERT_TRUE(st.seen);
  EXPECT_EQ(st.mode, ControlMode::kPosition);
  EXPECT_EQ(st.fault_word, firmware_if::kJointFaultSetpointExpired);
}

TEST(VirtualJointBoard, TheWatchdogsHoldIsKeptUntilIdle) {
  OneBoard b;
  held_in_torque_mode(b);
  for (int k = 0; k < 30; ++k) b.period();  // no setpoints: expired
  ASSERT_EQ(b.board.mode(), ControlMode::kPosition);
  const double r = b.board.position_reference_rad();
  b.setpoint(1.0);
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kTorque));
  b.period();
  EXPECT_EQ(b.board.mode(), ControlMode::kPosition) << "no way back to torque mode";
  EXPECT_DOUBLE_EQ(b.board.position_reference_rad(), r);
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kPosition));
  b.period();
  EXPECT_DOUBLE_EQ(b.board.position_reference_rad(), r) << "the hold is not restarted";
  b.send(firmware_if::encode_position_move(1, r + 0.05, 0.5));
  b.period();
  EXPECT_TRUE(b.board.moving()) << "POSITION_MOVE moves it (the host's hold posture)";
  b.send(firmware_if::encode_motor_command(MotorCommand::kControllerIdle, 1));
  b.period();
  EXPECT_EQ(b.board.fault_word(), 0u);
  EXPECT_EQ(b.board.mode(), ControlMode::kIdle);
  EXPECT_FALSE(b.board.running());
}

TEST(VirtualJointBoard, TheHostsSwitchToPositionModeIsBumpless) {
  OneBoard b;
  held_in_torque_mode(b);
  const double q0 = b.q;
  b.setpoint(b.load_Nm * std::sin(b.q));
  b.send(firmware_if::encode_set_control_mode(1, ControlMode::kPosition));
  b.period();
  ASSERT_EQ(b.board.mode(), ControlMode::kPosition);
  EXPECT_EQ(b.board.fault_word(), 0u);
  EXPECT_NEAR(b.board.position_integral_Nm(), 8.0, 0.05) << "the setpoint that held the load";
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    b.period();
    worst = std::max(worst, std::abs(b.q - q0));
  }
  EXPECT_LT(worst, 0.1 * 8.0 / kPositionKp_Nmprad);
  // From idle (the start-up) the integral starts at 0.
  OneBoard c;
  c.start(ControlMode::kPosition);
  EXPECT_EQ(c.board.position_integral_Nm(), 0.0);
}

TEST(VirtualJointBoard, AnInjectedSetpointExpiredActsAsTheWatchdog) {
  OneBoard b;
  held_in_torque_mode(b);
  const double last_setpoint = b.board.setpoint_Nm();
  b.board.inject_fault(firmware_if::kJointFaultSetpointExpired);
  EXPECT_EQ(b.board.mode(), ControlMode::kPosition);
  EXPECT_DOUBLE_EQ(b.board.position_integral_Nm(), last_setpoint);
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
