// The crane start-up (docs/design.md, start-up) over CAN (SIL mode 1,
// hil/runtime/controller_node.hpp): the robot hangs from the simulated crane with its feet free and
// its boards idle; the host starts them in position mode, homes every joint, calibrates the F/T
// offsets against the model's free-foot wrench, waits while the loop lowers the crane, switches to
// torque mode from the controller's gravity compensation and ramps the gains; then the robot
// stands. And the ways it refuses: boards that do not speak POSITION_MOVE, a homing that does not
// finish.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "hil/experiments/push_experiment.hpp"
#include "hil/sil/can_loop.hpp"
#include "hil/sil/sim_truth.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

using firmware_if::ControlMode;

// The simulated F/T sensors' offsets, per foot and axis (sensor frame), distinct on purpose.
constexpr std::array<std::array<double, 3>, 2> kForceOffset_N{
    {{6.0, -4.0, 12.0}, {-3.0, 8.0, -9.0}}};
constexpr std::array<std::array<double, 3>, 2> kTorqueOffset_Nm{
    {{0.25, -0.4, 0.1}, {-0.3, 0.15, 0.5}}};

CanLoopConfig crane_config() {
  CanLoopConfig c;
  c.node.crane.enabled = true;
  c.loop.controller.gain_ramp_s = 1.0;
  c.loop.sensors.ft_force_offset_N = kForceOffset_N;
  c.loop.sensors.ft_torque_offset_Nm = kTorqueOffset_Nm;
  return c;
}

TEST(CraneStartup, HomesCalibratesLowersAndSwitchesToTorque) {
  auto loop = std::make_unique<CanLoop>(crane_config());
  const ControllerNode& node = loop->node();
  EXPECT_EQ(node.state(), NodeState::kRunning);
  // The phases ended in order, each after the one before.
  const auto& t = loop->startup_phase_end_s();
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_GT(t[k], 0.0) << node_state_name(static_cast<NodeState>(k));
    if (k > 0) {
      EXPECT_GT(t[k], t[k - 1]) << node_state_name(static_cast<NodeState>(k));
    }
  }
  std::printf(
      "crane start-up: boards %.3f s, homed %.3f s, calibrated %.3f s, ground %.3f s, "
      "torque %.3f s\n",
      t[0], t[1], t[2], t[3], t[4]);
  // Every joint board in torque mode, running, no fault.
  for (int j = 0; j < model::kNumJoints; ++j) {
    const hil::VirtualJointBoard& b = loop->boards().joint_board(j);
    EXPECT_EQ(b.mode(), ControlMode::kTorque) << j;
    EXPECT_TRUE(b.running()) << j;
    EXPECT_EQ(b.fault_word(), 0u) << j;
  }
  // The calibration found the simulated offsets. Its error: the noise (0.5 N and 0.02 N m per
  // sample) averaged over 1000 samples, 0.016 N and 0.6 mN m; the model's free-foot wrench is
  // the plant's (no mismatch here), the robot still to the calibrator's bounds.
  const auto& offsets = node.interface().ft_offsets();
  double force_err = 0.0, torque_err = 0.0;
  for (std::size_t f = 0; f < 2; ++f) {
    for (std::size_t k = 0; k < 3; ++k) {
      force_err = std::max(force_err, std::abs(offsets[f].force_N[k] - kForceOffset_N[f][k]));
      torque_err = std::max(torque_err, std::abs(offsets[f].torque_Nm[k] - kTorqueOffset_Nm[f][k]));
    }
  }
  std::printf("F/T offsets recovered within %.3f N and %.4f N m\n", force_err, torque_err);
  EXPECT_LT(force_err, 0.1);
  EXPECT_LT(torque_err, 0.005);
  // The gains ramp up over 1 s, then the robot stands still on both feet.
  for (int k = 0; k < 3000; ++k) loop->step();
  EXPECT_EQ(node.state(), NodeState::kRunning);
  EXPECT_EQ(loop->controller().phase(), control::Phase::kTwoFeetBalance);
  EXPECT_DOUBLE_EQ(loop->controller().gain_scale(), 1.0);
  Truth truth;
  update_truth(loop->sim(), truth);
  EXPECT_LT(truth.data.v_WCom.norm(), 0.01) << "CoM speed, m/s";
  EXPECT_GT(truth.data.p_WCom.z(), 0.45) << "standing, not fallen";
}

// Records, every period, the torques the boards applied and whether all ran in torque mode.
class SwitchRecorder : public PeriodHook {
 public:
  void before_period(CanLoop&, double) noexcept override {}
  void after_period(CanLoop& loop, double) noexcept override {
    bool torque = true;
    for (int j = 0; j < model::kNumJoints; ++j) {
      torque = torque && loop.boards().joint_board(j).mode() == ControlMode::kTorque;
    }
    const model::JointVector& tau = loop.sim().state().tau_command_Nm;
    if (torque && !switched_) {
      switched_ = true;
      // The largest change of any joint's torque from the last position-mode period.
      for (int j = 0; j < model::kNumJoints; ++j) {
        const double d = std::abs(tau[j] - last_[j]);
        if (d > jump_Nm_) {
          jump_Nm_ = d;
          joint_ = j;
        }
      }
    }
    last_ = tau;
  }
  bool switched() const noexcept { return switched_; }
  double jump_Nm() const noexcept { return jump_Nm_; }
  int joint() const noexcept { return joint_; }

 private:
  model::JointVector last_ = model::JointVector::Zero();
  bool switched_ = false;
  double jump_Nm_ = 0.0;
  int joint_ = -1;
};

TEST(CraneStartup, TheSwitchToTorqueStartsFromTheHoldingTorques) {
  SwitchRecorder recorder;
  CanLoopConfig c = crane_config();
  c.hook = &recorder;
  auto loop = std::make_unique<CanLoop>(c);
  for (int k = 0; k < 10 && !recorder.switched(); ++k) loop->step();
  ASSERT_TRUE(recorder.switched());
  const double limit = model::icub_model().torque_limit_Nm[recorder.joint()];
  std::printf("largest torque change at the switch: %.2f N m (%s, limit %.1f N m)\n",
              recorder.jump_Nm(), model::kJointNames[recorder.joint()], limit);
  // Position mode held the standing robot's weight; the first torques hold the same weight
  // (gravity compensation under the contacts): no joint's torque changes by a tenth of its
  // limit.
  EXPECT_LT(recorder.jump_Nm(), 0.1 * limit) << model::kJointNames[recorder.joint()];
}

TEST(CraneStartup, BoardsWithoutPositionMoveAreRefused) {
  CanLoopConfig c = crane_config();
  c.boards.firmware.protocol_minor = 0;  // protocol 1.0: no POSITION_MOVE
  try {
    CanLoop loop(c);
    FAIL() << "the start-up went on with protocol 1.0 boards";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("speaks protocol 1.0, the start-up needs 1.1"), std::string::npos) << what;
  }
}

TEST(CraneStartup, AHomingThatDoesNotFinishStopsTheStartUp) {
  CanLoopConfig c = crane_config();
  c.node.crane.homing_timeout_s = 0.4;  // the joints move at 0.2 rad/s: not there in 0.4 s
  try {
    CanLoop loop(c);
    FAIL() << "the start-up went on without the joints at home";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("crane start-up, homing: joint"), std::string::npos) << what;
    EXPECT_NE(what.find("not at home after 0.4 s"), std::string::npos) << what;
  }
}

// SIGTERM's path while the boards home: straight to the shut-down, nothing sent in torque.
TEST(CraneStartup, AStopWhileHomingHoldsPositionWithoutTorqueMode) {
  CanLoopConfig c = crane_config();
  c.run_startup = false;
  auto loop = std::make_unique<CanLoop>(c);
  ControllerNode& node = loop->node();
  for (int k = 0; k < 1000 && node.state() != NodeState::kHoming; ++k) loop->step();
  ASSERT_EQ(node.state(), NodeState::kHoming);
  for (int k = 0; k < 200; ++k) loop->step();
  node.request_stop();
  loop->step();
  EXPECT_EQ(node.state(), NodeState::kStopping);
  EXPECT_EQ(node.stop_cause(), StopCause::kRequested);
  for (int k = 0; k < 100; ++k) loop->step();
  EXPECT_EQ(node.control_cycles(), 0u) << "the controller never ran";
  for (int j = 0; j < model::kNumJoints; ++j) {
    const hil::VirtualJointBoard& b = loop->boards().joint_board(j);
    EXPECT_EQ(b.mode(), ControlMode::kPosition) << j;
    EXPECT_TRUE(b.running()) << j << ": not idled while the robot is not supported";
    EXPECT_EQ(b.setpoints_received(), 0u) << j;
  }
  node.set_supported(true);  // on the crane
  for (int k = 0; k < 10 && node.state() != NodeState::kStopped; ++k) loop->step();
  EXPECT_EQ(node.state(), NodeState::kStopped);
}

// Every period of the start-up, homing to the gain ramp's end, without the heap.
TEST(CraneStartup, NoHeapThroughTheStartUp) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off (ASan)";
  CanLoopConfig c = crane_config();
  c.run_startup = false;
  auto loop = std::make_unique<CanLoop>(c);
  const ControllerNode& node = loop->node();
  testing::AllocationGuard guard;
  int periods = 0;
  while (node.state() != NodeState::kRunning && periods < 60000) {
    loop->step();
    ++periods;
  }
  for (int k = 0; k < 1100; ++k) loop->step();  // the 1 s gain ramp
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_EQ(node.state(), NodeState::kRunning) << node.error();
  EXPECT_GT(periods, 4000);  // homing, calibration, lowering: seconds
  EXPECT_DOUBLE_EQ(loop->controller().gain_scale(), 1.0);
}

// The README's experiment after the robot's own start-up: the push comes once the gains are up.
TEST(CraneStartup, ThePaperPushRecoversAfterTheCraneStartUp) {
  const PushExperiment e =
      load_push_experiment(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml");
  PushRunOptions run;
  run.transport = PushTransport::kCan;
  run.crane_startup = true;
  const PushResult r = run_push_experiment(e, nullptr, nullptr, run);
  std::printf("%s", format_push_result(e, r).c_str());
  ASSERT_TRUE(r.can.crane_startup);
  EXPECT_GT(r.push_start_s, r.can.startup_phase_end_s[4]);
  EXPECT_TRUE(r.triggered);
  EXPECT_TRUE(r.touched_down);
  // The start is where the landing put the feet (millimetres and a degree or two of yaw from the
  // settled standing start), so the swing does not land the standing run's 2 mm from its
  // target: within a tenth of the 0.3 m step.
  EXPECT_LT(r.landing_error_m, 0.03);
  EXPECT_EQ(r.can.rejected, 0u);
  EXPECT_EQ(r.can.unknown_source, 0u);
  EXPECT_TRUE(r.recovered);
}

}  // namespace
}  // namespace icub::hil
