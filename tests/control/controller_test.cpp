// The Controller's real-time and safety contract, in the closed loop with the simulator: no heap
// over 10,000 ticks, and bad inputs or an infeasible QP give finite torques within the limits
// and a fault flag, then the safe stop (never zero torque): a joint or the IMU bad for
// max_invalid_input_ticks ticks is ridden through, one more stops (cycle-exact, per source); an
// F/T bad degrades (Command::degraded) and never stops. Config errors name the field.
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"
#include "tests/tools/balance_loop.hpp"

namespace icub::control {
namespace {

using testing::BalanceLoop;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every torque finite and within the shared limit table.
::testing::AssertionResult torques_valid(const Command& c) {
  const model::Model& m = model::icub_model();
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (!std::isfinite(c.tau_Nm[j]) || std::abs(c.tau_Nm[j]) > m.torque_limit_Nm[j]) {
      return ::testing::AssertionFailure() << model::kJointNames[j] << " tau " << c.tau_Nm[j]
                                           << " limit " << m.torque_limit_Nm[j];
    }
  }
  return ::testing::AssertionSuccess();
}

void settle(BalanceLoop& loop, int ticks = 500) {
  for (int k = 0; k < ticks; ++k) loop.step();
  ASSERT_EQ(loop.controller().phase(), Phase::kTwoFeetBalance);
}

TEST(Controller, NoHeapAllocationOverTenThousandTicks) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  BalanceLoop loop;
  settle(loop);
  loop.controller().request_one_foot_balance();
  testing::AllocationGuard guard;
  for (int k = 0; k < 10000; ++k) loop.step();  // shift, unload, lift, one foot
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_EQ(loop.controller().phase(), Phase::kOneFootBalance);
}

TEST(Controller, NanJointRidesThroughWithAFaultFlag) {
  BalanceLoop loop;
  settle(loop);
  for (int k = 0; k < 5; ++k) {
    const Command& c = loop.step([](SensorState& s) { s.joint_position_rad[20] = kNaN; });
    EXPECT_TRUE(torques_valid(c));
    EXPECT_TRUE(c.faults & kFaultInvalidJoint);
    EXPECT_EQ(c.phase, Phase::kTwoFeetBalance) << "a few bad samples are ridden through";
  }
  for (int k = 0; k < 500; ++k) EXPECT_TRUE(torques_valid(loop.step()));
  EXPECT_EQ(loop.controller().phase(), Phase::kTwoFeetBalance);
}

TEST(Controller, PersistentBadInputsEndInTheSafeStop) {
  // Cycle-exact: max_invalid_input_ticks bad ticks of a leg or torso joint are ridden through,
  // the next one stops.
  const int allowance = ControllerConfig{}.safety.max_invalid_input_ticks;
  struct Case {
    const char* name;
    std::uint32_t bit;
    void (*tamper)(SensorState&);
  };
  const Case cases[] = {
      {"NaN joint velocity", kFaultInvalidJoint,
       [](SensorState& s) { s.joint_velocity_radps[0] = kNaN; }},
      {"joint beyond its range", kFaultInvalidJoint,
       [](SensorState& s) { s.joint_position_rad[15] += 2.0; }},
      {"joint flagged invalid (an implausible frame, a silent board)", kFaultInvalidJoint,
       [](SensorState& s) { s.joint_status[20].valid = false; }},
      {"stale joint", kFaultStaleSensor, [](SensorState& s) { s.joint_status[11].age_s = 0.05; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    BalanceLoop loop;
    settle(loop);
    for (int k = 1; k <= allowance; ++k) {
      const Command& cmd = loop.step(c.tamper);
      ASSERT_TRUE(torques_valid(cmd)) << "tick " << k;
      EXPECT_TRUE(cmd.faults & c.bit);
      ASSERT_EQ(cmd.phase, Phase::kTwoFeetBalance) << "bad tick " << k << " is ridden through";
      EXPECT_EQ(loop.controller().diagnostics().invalid_input_ticks, k);
      EXPECT_EQ(cmd.degraded, kDegradedNone);
    }
    EXPECT_EQ(loop.step(c.tamper).phase, Phase::kSafeStop) << "bad tick " << allowance + 1;
    // The safe stop holds the posture: torques are not zero and stay valid.
    for (int k = 0; k < 200; ++k) {
      const Command& cmd = loop.step(c.tamper);
      ASSERT_TRUE(torques_valid(cmd));
      EXPECT_GT(cmd.tau_Nm.norm(), 1.0);
    }
  }
}

TEST(Controller, AnArmJointOrTheImuLostDegradesAndNeverStops) {
  // Cycle-exact: the same allowance, then the source is lost: the arm held or the base from the
  // feet, stepping ended, balancing on two feet.
  const int allowance = ControllerConfig{}.safety.max_invalid_input_ticks;
  struct Case {
    const char* name;
    std::uint32_t lost;
    void (*tamper)(SensorState&);
  };
  const Case cases[] = {
      {"NaN arm joint velocity", kDegradedArmHeld,
       [](SensorState& s) { s.joint_velocity_radps[3] = kNaN; }},
      {"arm joint flagged invalid", kDegradedArmHeld,
       [](SensorState& s) { s.joint_status[10].valid = false; }},
      {"non-unit IMU quaternion", kDegradedImu,
       [](SensorState& s) { s.imu.orientation_xyzw *= 2.0; }},
      {"IMU flagged invalid", kDegradedImu, [](SensorState& s) { s.imu.status.valid = false; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    BalanceLoop loop;
    settle(loop);
    for (int k = 1; k <= allowance; ++k) {
      const Command& cmd = loop.step(c.tamper);
      ASSERT_EQ(cmd.phase, Phase::kTwoFeetBalance);
      EXPECT_EQ(cmd.degraded & kDegradedTwoFeetOnly, 0u)
          << "bad tick " << k << " is ridden through";
    }
    const Command& lost = loop.step(c.tamper);
    EXPECT_EQ(lost.degraded & (c.lost | kDegradedTwoFeetOnly), c.lost | kDegradedTwoFeetOnly);
    loop.controller().request_one_foot_balance();
    for (int k = 0; k < 2000; ++k) {
      const Command& cmd = loop.step(c.tamper);
      ASSERT_TRUE(torques_valid(cmd));
      ASSERT_EQ(cmd.phase, Phase::kTwoFeetBalance) << "no one-foot balance once a source is lost";
    }
  }
}

TEST(Controller, RideThroughIsPerSourceAndRestartsAfterAGoodTick) {
  const int allowance = ControllerConfig{}.safety.max_invalid_input_ticks;
  BalanceLoop loop;
  settle(loop);
  // Joint 3 bad for the allowance, one good tick, bad again: never more than the allowance in
  // a row, no stop.
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < allowance; ++k) {
      ASSERT_EQ(loop.step([](SensorState& s) { s.joint_status[3].valid = false; }).phase,
                Phase::kTwoFeetBalance);
    }
    EXPECT_EQ(loop.step().phase, Phase::kTwoFeetBalance);
    EXPECT_EQ(loop.controller().diagnostics().invalid_input_ticks, 0);
  }
  // Two sources taking turns, each bad for fewer ticks than the allowance: counted per source.
  for (int k = 0; k < 4 * allowance; ++k) {
    const bool first = (k / (allowance / 2)) % 2 == 0;
    const Command& c = loop.step([&](SensorState& s) {
      if (first) {
        s.joint_status[5].valid = false;
      } else {
        s.imu.status.valid = false;
      }
    });
    ASSERT_EQ(c.phase, Phase::kTwoFeetBalance) << "tick " << k;
    ASSERT_TRUE(torques_valid(c));
  }
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(torques_valid(loop.step()));
  EXPECT_EQ(loop.controller().phase(), Phase::kTwoFeetBalance);
}

TEST(Controller, AnUnusableFtDegradesAndNeverStops) {
  const int allowance = ControllerConfig{}.safety.max_invalid_input_ticks;
  struct Case {
    const char* name;
    std::uint32_t fault;
    std::uint32_t degraded;
    void (*tamper)(SensorState&);
  };
  const Case cases[] = {
      {"NaN left F/T", kFaultInvalidFt, kDegradedLeftFt,
       [](SensorState& s) { s.foot_ft[0].force_N.z() = kNaN; }},
      {"right F/T flagged invalid (a spike, saturated)", kFaultInvalidFt, kDegradedRightFt,
       [](SensorState& s) { s.foot_ft[1].status.valid = false; }},
      {"stale left F/T (lost)", kFaultStaleSensor, kDegradedLeftFt,
       [](SensorState& s) {
         s.foot_ft[0].status.valid = false;
         s.foot_ft[0].status.age_s = 1.0;
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    BalanceLoop loop;
    settle(loop);
    EXPECT_EQ(loop.controller().command().degraded, kDegradedNone) << "none without a fault";
    for (int k = 0; k < 50 * allowance; ++k) {
      const Command& cmd = loop.step(c.tamper);
      ASSERT_TRUE(torques_valid(cmd)) << "tick " << k;
      ASSERT_EQ(cmd.phase, Phase::kTwoFeetBalance) << "tick " << k;
      ASSERT_EQ(cmd.degraded, c.degraded | kDegradedPlacementLip) << "tick " << k;
      EXPECT_TRUE(cmd.faults & c.fault);
      EXPECT_EQ(loop.controller().diagnostics().invalid_input_ticks, 0);
    }
    const Command& cmd = loop.step();
    EXPECT_EQ(cmd.degraded, kDegradedNone) << "this tick's, not sticky";
    EXPECT_TRUE(cmd.faults & c.fault) << "the fault bit is sticky";
  }
  // With the LIP configured, nothing to fall back from: only the F/T's bit.
  hil::InProcessLoopConfig lip;
  lip.controller.step.model = PlacementModel::kLip;
  BalanceLoop loop(lip);
  settle(loop);
  EXPECT_EQ(loop.step([](SensorState& s) { s.foot_ft[1].status.valid = false; }).degraded,
            kDegradedRightFt);
}

TEST(Controller, InfeasibleQpHoldsTorquesThenStopsSafely) {
  BalanceLoop loop;
  settle(loop);
  const model::JointVector tau_before = loop.controller().command().tau_Nm;
  ContactParameters bad = loop.controller().config().contact;
  std::swap(bad.cop_rectangle.x_min, bad.cop_rectangle.x_max);  // no CoP satisfies it
  loop.controller().set_contact_parameters(bad);
  const int allowance = ControllerConfig{}.safety.max_failed_ticks;
  for (int k = 0; k < allowance; ++k) {
    const Command& c = loop.step();
    ASSERT_TRUE(torques_valid(c));
    EXPECT_TRUE(c.faults & kFaultQpInfeasible);
    EXPECT_EQ(loop.controller().diagnostics().wrenches.status, QpStatus::kInfeasible);
    EXPECT_EQ(c.phase, Phase::kTwoFeetBalance);
    EXPECT_LT((c.tau_Nm - tau_before).cwiseAbs().maxCoeff(), 1e-12) << "the last good torques";
  }
  const Command& c = loop.step();
  EXPECT_EQ(c.phase, Phase::kSafeStop);
  EXPECT_TRUE(torques_valid(c));
  EXPECT_GT(c.tau_Nm.norm(), 1.0);
}

TEST(Controller, ConfigErrorsNameTheField) {
  auto message_of = [](const ControllerConfig& c) {
    try {
      Controller controller(model::icub_model(), c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ControllerConfig c;
  c.contact.friction_coefficient = -1.0;
  EXPECT_NE(message_of(c).find("controller.contact.friction_coefficient"), std::string::npos);
  c = ControllerConfig{};
  c.sequence.shift_duration_s = 0.0;
  EXPECT_NE(message_of(c).find("controller.sequence.shift_duration_s"), std::string::npos);
  c = ControllerConfig{};
  c.sequence.com_target_y_m = 0.05;
  EXPECT_NE(message_of(c).find("controller.sequence.com_target_y_m"), std::string::npos);
  c = ControllerConfig{};
  c.estimator.contact_on_N = 1.0;  // below contact_off_N: the estimator's own check
  EXPECT_NE(message_of(c).find("controller.estimator.contact_on_N"), std::string::npos);
  c = ControllerConfig{};
  c.step.min_swing_fraction = 1.5;
  EXPECT_NE(message_of(c).find("step.min_swing_fraction"), std::string::npos);
  c = ControllerConfig{};
  c.step.limits.min_feet_distance_m = 0.4;  // beyond max_step_length_m
  EXPECT_NE(message_of(c).find("step.limits."), std::string::npos);
  c = ControllerConfig{};
  c.step.trigger_angular_momentum_gain = -1.0;
  EXPECT_NE(message_of(c).find("step.trigger_angular_momentum_gain"), std::string::npos);
  c = ControllerConfig{};
  c.step.swing.step_time_s = -1.0;  // the swing trajectory's own check
  EXPECT_NE(message_of(c).find("step_time_s"), std::string::npos);
  EXPECT_EQ(message_of(ControllerConfig{}), "");
}

// --- The activation gain ramp of the crane start-up (ControllerConfig::gain_ramp_s) -------------

// The controller with every feedback gain at zero: the s = 0 feed-forward by definition.
ControllerConfig feedback_gains_zero() {
  ControllerConfig c;
  c.momentum = MomentumGains{0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  c.postural.kp_1ps2 = 0.0;
  c.postural.kd_1ps = 0.0;
  c.contact_feedback.kp_1ps2 = 0.0;
  c.contact_feedback.kd_1ps = 0.0;
  c.friction.viscous_fraction = 0.0;
  return c;
}

testing::BalanceLoopConfig with_ramp(double ramp_s) {
  testing::BalanceLoopConfig c;
  c.controller.gain_ramp_s = ramp_s;
  c.controller.friction.viscous_fraction = 0.5;  // scaled too: on, so that it is checked
  return c;
}

// The first command after activate() with a ramp is the feed-forward alone (gravity compensation
// with the QP's contact wrenches), also when the robot still moves (the crane just set it down):
// no feedback term, whatever the velocities. It carries the weight.
TEST(ControllerGainRamp, FirstCommandIsTheGravityCompensation) {
  testing::BalanceLoopConfig ff_config;
  ff_config.controller = feedback_gains_zero();
  const testing::BalanceLoopConfig ramp_config = with_ramp(1.0);
  // Still (the settled standing robot) and moving (0.3 rad/s on the legs, as being set down).
  auto still = [](SensorState&) {};
  auto moving = [](SensorState& s) { s.joint_velocity_radps.tail<12>().setConstant(0.3); };
  for (int c = 0; c < 2; ++c) {
    SCOPED_TRACE(c == 0 ? "still" : "moving");
    BalanceLoop ramp(ramp_config), ff(ff_config), full;
    EXPECT_EQ(ramp.controller().gain_scale(), 0.0);
    EXPECT_TRUE(ramp.controller().ramping());
    EXPECT_EQ(full.controller().gain_scale(), 1.0);
    auto first = [&](BalanceLoop& loop) {
      return model::JointVector(c == 0 ? loop.step(still).tau_Nm : loop.step(moving).tau_Nm);
    };
    const model::JointVector tau_ramp = first(ramp), tau_ff = first(ff), tau_full = first(full);
    EXPECT_EQ(ramp.controller().gain_scale(), 0.0);
    EXPECT_TRUE(torques_valid(ramp.controller().command()));
    EXPECT_LT((tau_ramp - tau_ff).cwiseAbs().maxCoeff(), 1e-12);
    // The QP's wrenches carry the weight: the desired momentum rate is zero (regulariser aside).
    const ContactWrenchSolution& w = ramp.controller().diagnostics().wrenches;
    const double weight = ramp.controller().data().mass_kg * -model::icub_model().gravity_W.z();
    EXPECT_NEAR(w.w_C[0](2) + w.w_C[1](2), weight, 0.01 * weight);
    const double diff = (tau_ramp - tau_full).cwiseAbs().maxCoeff();
    std::printf(
        "  %s: gravity compensation - full controller, first tick: max %.4f N m (|tau| "
        "max %.2f N m)\n",
        c == 0 ? "still" : "moving", diff, tau_full.cwiseAbs().maxCoeff());
    if (c == 1) {
      // The velocity feedback the full controller adds is what the ramp leaves out.
      EXPECT_GT(diff, 1.0);
    }
  }
}

// During the ramp the torques change continuously: the largest per-tick change stays below the
// one the full controller makes on the same settling robot (its feedback at full from the first
// tick), and the scale rises monotonically to exactly 1 at gain_ramp_s, then stays there.
TEST(ControllerGainRamp, TorquesContinuousAndScaleReachesOneAtTheRampTime) {
  const double ramp_s = 1.0;
  const int ramp_ticks = 1000;
  BalanceLoop ramp(with_ramp(ramp_s));
  testing::BalanceLoopConfig full_config;
  full_config.controller.friction.viscous_fraction = 0.5;
  BalanceLoop full(full_config);
  model::JointVector last_ramp = ramp.step().tau_Nm, last_full = full.step().tau_Nm;
  double max_step_ramp = 0.0, max_step_full = 0.0, last_scale = 0.0;
  for (int k = 1; k < ramp_ticks + 200; ++k) {
    const Command& c = ramp.step();
    ASSERT_TRUE(torques_valid(c));
    const double s = ramp.controller().gain_scale();
    ASSERT_GE(s, last_scale) << "tick " << k;
    if (k < ramp_ticks) {
      ASSERT_LT(s, 1.0) << "tick " << k;
      ASSERT_TRUE(ramp.controller().ramping());
    } else {
      ASSERT_EQ(s, 1.0) << "tick " << k;
      ASSERT_FALSE(ramp.controller().ramping());
    }
    last_scale = s;
    max_step_ramp = std::max(max_step_ramp, (c.tau_Nm - last_ramp).cwiseAbs().maxCoeff());
    last_ramp = c.tau_Nm;
    const Command& f = full.step();
    max_step_full = std::max(max_step_full, (f.tau_Nm - last_full).cwiseAbs().maxCoeff());
    last_full = f.tau_Nm;
  }
  std::printf("  largest per-tick torque change: ramp %.4f N m, full gains %.4f N m\n",
              max_step_ramp, max_step_full);
  EXPECT_LE(max_step_ramp, max_step_full);
  EXPECT_EQ(ramp.controller().phase(), Phase::kTwoFeetBalance);
  EXPECT_GT(ramp.controller().estimate().com_height_m, ControllerConfig{}.safety.min_com_height_m);
}

// A one-foot request during the ramp (so any step) waits for its end; then it is taken.
TEST(ControllerGainRamp, OneFootBalanceAndSteppingWaitForTheRampEnd) {
  BalanceLoop loop(with_ramp(1.0));
  settle(loop);  // 500 ticks: two-feet balance, half way up the ramp
  loop.controller().request_one_foot_balance();
  int k = 500;
  for (; k < 1000; ++k) {
    ASSERT_EQ(loop.step().phase, Phase::kTwoFeetBalance) << "tick " << k;
    ASSERT_TRUE(loop.controller().ramping());
  }
  EXPECT_EQ(loop.step().phase, Phase::kShiftCom) << "tick " << k;
  EXPECT_EQ(loop.controller().gain_scale(), 1.0);
}

TEST(ControllerGainRamp, NoHeapAllocationDuringTheRamp) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  BalanceLoop loop(with_ramp(1.0));
  loop.step();
  testing::AllocationGuard guard;
  for (int k = 0; k < 1500; ++k) loop.step();
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_EQ(loop.controller().gain_scale(), 1.0);
}

TEST(ControllerGainRamp, InvalidRampNamesTheField) {
  for (const double bad : {-0.5, kNaN, std::numeric_limits<double>::infinity(), 1e30}) {
    ControllerConfig c;
    c.gain_ramp_s = bad;
    try {
      Controller controller(model::icub_model(), c);
      ADD_FAILURE() << "gain_ramp_s " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("controller.gain_ramp_s"), std::string::npos)
          << e.what();
    }
  }
  // The 100 Hz profile: the same ramp time in its own periods.
  ControllerConfig c = controller_config_100hz();
  c.gain_ramp_s = 0.5;
  Controller controller(model::icub_model(), c);
  EXPECT_EQ(controller.gain_scale(), 0.0);
}

}  // namespace
}  // namespace icub::control
