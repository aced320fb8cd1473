// The host half's lifecycle (hil/runtime/controller_node.hpp) in SIL mode 1: start-up on the crane
// into torque mode, the first setpoints in the period start-up ends, and the ways out: a requested
// stop (SIGTERM's path) and the controller's own safe stop (a stale IMU) both switch every joint
// board to position hold in the period of the safe stop (the controller's torque hold only until
// the switch is read back; or after safe_stop_switch_delay_s), then idle once the robot is
// supported. A short SIL run, so it is a unit test (it runs under ASan/UBSan too).
#include "hil/runtime/controller_node.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "hil/sil/can_loop.hpp"

namespace icub::hil {
namespace {

using firmware_if::ControlMode;

bool all_joint_boards(CanLoop& loop, ControlMode mode, bool running) {
  for (int j = 0; j < model::kNumJoints; ++j) {
    const hil::VirtualJointBoard& b = loop.boards().joint_board(j);
    if (b.mode() != mode || b.running() != running) return false;
  }
  return true;
}

TEST(ControllerNode, StartsUpOnTheCraneIntoTorqueMode) {
  auto loop = std::make_unique<CanLoop>();
  const ControllerNode& node = loop->node();
  EXPECT_EQ(node.state(), NodeState::kRunning);
  EXPECT_EQ(node.control_cycles(), 1u);  // the first tick in the period start-up ended
  EXPECT_TRUE(all_joint_boards(*loop, ControlMode::kTorque, true));
  // The crane held the robot through the start-up and the period of the first setpoints.
  EXPECT_EQ(loop->crane_cycles(), loop->cycles() - 1);
  EXPECT_GT(loop->crane_cycles(), 5);
  for (int k = 0; k < 500; ++k) loop->step();
  EXPECT_EQ(loop->crane_cycles(), loop->cycles() - 501);
  EXPECT_EQ(node.control_cycles(), 501u);
  EXPECT_EQ(loop->controller().phase(), control::Phase::kTwoFeetBalance);
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_EQ(loop->boards().joint_board(j).fault_word(), 0u) << j;
    EXPECT_GT(loop->boards().joint_board(j).setpoints_received(), 490u) << j;
  }
}

// Runs until the node reaches `state` (at most `periods`); returns the periods it took.
int run_until(CanLoop& loop, NodeState state, int periods) {
  for (int k = 0; k < periods; ++k) {
    if (loop.node().state() == state) return k;
    loop.step();
  }
  return loop.node().state() == state ? periods : -1;
}

TEST(ControllerNode, ARequestedStopHoldsAtOnceThenIdlesOnceSupported) {
  auto loop = std::make_unique<CanLoop>();
  for (int k = 0; k < 300; ++k) loop->step();
  ControllerNode& node = loop->node();
  EXPECT_EQ(node.config().safe_stop_switch_delay_s, 0.0);
  node.request_stop();
  loop->step();
  EXPECT_EQ(node.state(), NodeState::kSafeStop);
  EXPECT_EQ(node.stop_cause(), StopCause::kRequested);
  EXPECT_EQ(loop->controller().phase(), control::Phase::kSafeStop);
  // SET_CONTROL_MODE position and its read-back go out in the period of the safe stop, 46
  // polling frames on buses at 59-74% load: the switch and its read-back take a few periods,
  // the controller's torque hold runs until then, not after.
  int position = 0;
  for (int j = 0; j < model::kNumJoints; ++j)
    position += loop->boards().joint_board(j).mode() == ControlMode::kPosition;
  EXPECT_GT(position, 0) << "the first boards switched in the period of the safe stop";
  const int switching = run_until(*loop, NodeState::kStopping, 20);
  std::printf(
      "requested stop: %d of 23 boards in position mode after the first period, all "
      "read back after %d more\n",
      position, switching);
  EXPECT_GE(switching, 1);
  EXPECT_LE(switching, 8);
  EXPECT_TRUE(all_joint_boards(*loop, ControlMode::kPosition, true));
  const std::uint64_t cycles = node.control_cycles();
  for (int k = 0; k < 100; ++k) loop->step();
  EXPECT_EQ(node.control_cycles(), cycles) << "no torque hold once the boards hold";
  EXPECT_EQ(node.state(), NodeState::kStopping);  // not supported: the boards keep holding
  EXPECT_TRUE(all_joint_boards(*loop, ControlMode::kPosition, true));
  EXPECT_GT(loop->sim().state().q.z(), 0.4);  // standing: the base did not drop
  // Each board's reference went to the controller's hold posture.
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double sent =
        firmware_if::kIcubDegRad *
        std::nearbyint(loop->controller().hold_posture()[j] / firmware_if::kIcubDegRad);
    EXPECT_NEAR(loop->boards().joint_board(j).position_reference_rad(), sent, 1e-9)
        << model::kJointNames[j];
  }
  EXPECT_EQ(node.interface().shutdown_unheld_joints(), 0u);
  EXPECT_STREQ(node.error(), "");
  node.set_supported(true);
  ASSERT_GE(run_until(*loop, NodeState::kStopped, 100), 0);
  for (int k = 0; k < 3; ++k) loop->step();
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_FALSE(loop->boards().joint_board(j).running()) << j;
    EXPECT_EQ(loop->boards().joint_board(j).fault_word(), 0u) << j;  // no watchdog expiry
  }
}

TEST(ControllerNode, TheSwitchCanBeDelayed) {
  CanLoopConfig c;
  c.node.safe_stop_switch_delay_s = 0.5;
  auto loop = std::make_unique<CanLoop>(c);
  for (int k = 0; k < 300; ++k) loop->step();
  loop->node().request_stop();
  loop->step();
  EXPECT_EQ(loop->node().state(), NodeState::kSafeStop);
  EXPECT_TRUE(all_joint_boards(*loop, ControlMode::kTorque, true));  // the torque hold, alone
  const int held = run_until(*loop, NodeState::kStopping, 1000);
  EXPECT_GE(held, 500);
  EXPECT_LE(held, 508);
  for (int k = 0; k < 20; ++k) loop->step();
  EXPECT_TRUE(all_joint_boards(*loop, ControlMode::kPosition, true));
}

TEST(ControllerNode, TheControllersOwnSafeStopTakesTheSamePath) {
  auto loop = std::make_unique<CanLoop>();
  for (int k = 0; k < 300; ++k) loop->step();
  // A leg encoder (l_ankle_roll's) reading out of range: the controller's own stop.
  loop->boards().joint_board(16).inject_position_value(10.0);
  const int periods = run_until(*loop, NodeState::kSafeStop, 200);
  ASSERT_GE(periods, 0) << "the controller never stopped";
  EXPECT_EQ(loop->node().stop_cause(), StopCause::kControllerFault);
  EXPECT_NE(loop->controller().command().faults & control::kFaultInvalidJoint, 0u);
  std::printf("leg encoder out of range: safe stop after %d periods\n", periods);
  ASSERT_GE(run_until(*loop, NodeState::kStopping, 5), 0);
  EXPECT_TRUE(all_joint_boards(*loop, ControlMode::kPosition, true));
}

}  // namespace
}  // namespace icub::hil
