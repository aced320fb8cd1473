// What follows a safe stop in SIL mode 1 (hil/sil/can_loop.hpp), on one foot: the boards' position
// hold (hil/sil/virtual_boards.hpp) keeps the robot standing, judged seconds after the stop with
// the simulator's fall detector. A controller overrun (CanLoop::skip_host_periods) shorter than the
// boards' 20 ms setpoint watchdog is ridden through; a longer one ends in the boards' own hold
// (SetpointExpired) and the host's stop. A board that cannot switch (silent, its bus off) does
// not fail the stop: the others hold, the node names it.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "hil/sil/can_loop.hpp"
#include "hil/sil/sim_truth.hpp"
#include "sim/fall_detector.hpp"

namespace icub::hil {
namespace {

using firmware_if::ControlMode;

constexpr double kPeriod = 0.001;

// The robot on its left foot, settled (the paper's set-up: two feet, then one-foot balance).
std::unique_ptr<CanLoop> on_one_foot() {
  auto loop = std::make_unique<CanLoop>();
  for (int k = 0; k < 500; ++k) loop->step();
  loop->controller().request_one_foot_balance();
  for (int k = 0; k < 8000 && loop->controller().phase() != control::Phase::kOneFootBalance; ++k)
    loop->step();
  EXPECT_EQ(loop->controller().phase(), control::Phase::kOneFootBalance);
  for (int k = 0; k < 1000; ++k) loop->step();
  return loop;
}

struct Outcome {
  double fall_s = -1.0;  // when the fall detector first fired, from the start of the run; -1: never
  sim::FallReason reason = sim::FallReason::kNone;
  double stop_s = -1.0;  // the node left kRunning, from the start of the run
  double tilt_deg = 0.0, base_height_m = 0.0, com_z_m = 0.0;  // at the end
  double com_speed_1s_mps = 0.0;  // the CoM's largest speed over the last second
  double max_tilt_deg = 0.0;
};

// Runs `seconds` with the fall detector on the simulator's truth every period.
Outcome run(CanLoop& loop, double seconds) {
  Outcome o;
  Truth truth;
  const int periods = static_cast<int>(std::lround(seconds / kPeriod));
  for (int k = 0; k < periods; ++k) {
    loop.step();
    const double t = (k + 1) * kPeriod;
    if (o.stop_s < 0.0 && loop.node().state() != NodeState::kRunning) o.stop_s = t;
    update_truth(loop.sim(), truth);
    const sim::FallStatus f =
        sim::detect_fall(loop.sim().model(), truth.data, sim::FallThresholds{});
    o.max_tilt_deg = std::max(o.max_tilt_deg, f.tilt_deg);
    if (f.fallen && o.fall_s < 0.0) {
      o.fall_s = t;
      o.reason = f.reason;
    }
    if (k >= periods - 1000) {
      o.com_speed_1s_mps = std::max(o.com_speed_1s_mps, truth.data.v_WCom.norm());
    }
    o.tilt_deg = f.tilt_deg;
    o.base_height_m = f.base_height_m;
    o.com_z_m = truth.data.p_WCom.z();
  }
  return o;
}

void print(const char* what, const Outcome& o) {
  std::printf(
      "[can-loop-stop] %s: stop at %.3f s; fall %s at %.3f s; end: tilt %.2f deg (max %.2f), "
      "base %.3f m, CoM z %.3f m, CoM speed up to %.1f mm/s over the last 1 s\n",
      what, o.stop_s, o.fall_s < 0.0 ? "none" : sim::to_string(o.reason), o.fall_s, o.tilt_deg,
      o.max_tilt_deg, o.base_height_m, o.com_z_m, 1e3 * o.com_speed_1s_mps);
}

bool joint_boards_hold(CanLoop& loop, std::uint32_t except = 0) {
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (((except >> j) & 1u) != 0) continue;
    const VirtualJointBoard& b = loop.boards().joint_board(j);
    if (b.mode() != ControlMode::kPosition || !b.running()) return false;
  }
  return true;
}

// Standing at the end of a run: no fall (base height, tilt, only the soles touching), the CoM
// slower than 5 mm/s over the last second, the left (stance) foot carrying the weight alone.
void expect_standing_on_the_left_foot(CanLoop& loop, const Outcome& o) {
  EXPECT_LT(o.fall_s, 0.0) << sim::to_string(o.reason);
  EXPECT_LT(o.com_speed_1s_mps, 0.005);
  const double weight_N = loop.sim().model().total_mass_kg * loop.sim().model().gravity_W.norm();
  EXPECT_GT(std::abs(loop.readings().foot_ft[0].force_N.z()), 0.9 * weight_N);
  EXPECT_LT(std::abs(loop.readings().foot_ft[1].force_N.z()), 0.05 * weight_N);
}

// The largest joint torque the controller commands over `periods` periods.
double largest_torque(CanLoop& loop, int periods) {
  double worst = 0.0;
  for (int k = 0; k < periods; ++k)
    worst = std::max(worst, loop.step().tau_Nm.cwiseAbs().maxCoeff());
  return worst;
}

TEST(CanLoopStop, TheHoldsIntegralLimitCoversTheStandingRobotsStaticLoads) {
  // A bumpless hold carries a load only up to the integral's limit.
  auto two = std::make_unique<CanLoop>();
  for (int k = 0; k < 1000; ++k) two->step();
  const double on_two = largest_torque(*two, 500);
  auto one = on_one_foot();
  const double on_one = largest_torque(*one, 500);
  std::printf(
      "[can-loop-stop] largest static joint torque: %.1f N m on two feet, %.1f N m on one "
      "foot; integral limit %.1f N m\n",
      on_two, on_one, kPositionIntegralLimit_Nm);
  EXPECT_LT(on_two, kPositionIntegralLimit_Nm);
  EXPECT_LT(on_one, 0.9 * kPositionIntegralLimit_Nm);
}

TEST(CanLoopStop, ARequestedStopOnOneFootEndsStandingInTheBoardsHold) {
  auto loop = on_one_foot();
  loop->node().request_stop();
  const Outcome o = run(*loop, 6.0);
  print("requested stop on one foot", o);
  EXPECT_EQ(loop->node().state(), NodeState::kStopping) << "held, not supported";
  EXPECT_TRUE(joint_boards_hold(*loop));
  EXPECT_LT(o.stop_s, 0.0011);
  expect_standing_on_the_left_foot(*loop, o);
}

TEST(CanLoopStop, ASilentBoardDoesNotFailTheStopAndTheOthersHold) {
  auto loop = on_one_foot();
  const int knee = 20;  // r_knee, the lifted leg's
  loop->boards().joint_board(knee).set_silent(true);
  const Outcome o = run(*loop, 6.0);
  print("silent r_knee board on one foot", o);
  EXPECT_EQ(loop->node().state(), NodeState::kStopping);
  EXPECT_EQ(loop->node().interface().shutdown_unheld_joints(), 1u << knee);
  EXPECT_NE(std::string(loop->node().error()).find("r_knee"), std::string::npos)
      << loop->node().error();
  EXPECT_TRUE(joint_boards_hold(*loop, 1u << knee));
  // The dead knee's shank swings: no fall, but the CoM still sways (not at rest).
  EXPECT_LT(o.fall_s, 0.0) << sim::to_string(o.reason);
}

TEST(CanLoopStop, ABusOffEndsInTheWatchdogsHoldOnThatBusAndTheHostsOnTheOthers) {
  auto loop = on_one_foot();
  const int left_hip = 3;  // bus index: l_hip_pitch, l_hip_roll, l_hip_yaw
  loop->set_host_bus_off(left_hip, true);
  const Outcome o = run(*loop, 6.0);
  print("bus-off left_hip on one foot", o);
  EXPECT_EQ(loop->node().state(), NodeState::kStopping);
  EXPECT_EQ(loop->node().interface().shutdown_unheld_joints(), 0b111u << 11);
  EXPECT_TRUE(joint_boards_hold(*loop)) << "the stance hip's boards hold on their watchdog";
  for (int j = 11; j < 14; ++j) {
    EXPECT_NE(loop->boards().joint_board(j).fault_word() & firmware_if::kJointFaultSetpointExpired,
              0u);
  }
  expect_standing_on_the_left_foot(*loop, o);
}

// A controller overrun of n host periods on one foot (CanLoop::skip_host_periods: no read, update
// or write; the boards keep their last setpoints), judged 3 s after the burst. The boards'
// watchdog (20 ms) expires from 21 missed setpoints on.
class CanLoopOverrun : public ::testing::TestWithParam<int> {};

TEST_P(CanLoopOverrun, ShortBurstsRideThroughLongOnesEndInTheBoardsHoldAndTheHostsStop) {
  const int n = GetParam();
  auto loop = on_one_foot();
  loop->skip_host_periods(n);
  const Outcome o = run(*loop, n * kPeriod + 3.0);
  char what[64];
  std::snprintf(what, sizeof what, "overrun of %d periods on one foot", n);
  print(what, o);
  EXPECT_EQ(loop->host_periods_skipped(), n);
  int expired = 0;
  for (int j = 0; j < model::kNumJoints; ++j) {
    expired +=
        (loop->boards().joint_board(j).fault_word() & firmware_if::kJointFaultSetpointExpired) != 0;
  }
  const double watchdog_s = loop->node().interface().topology().buses[0].boards[0].joint.watchdog_s;
  if (n * kPeriod <= watchdog_s + 1e-9) {
    EXPECT_EQ(expired, 0);
    EXPECT_EQ(loop->node().state(), NodeState::kRunning) << "ridden through";
    EXPECT_EQ(loop->controller().phase(), control::Phase::kOneFootBalance);
    EXPECT_EQ(loop->controller().command().faults, 0u);
  } else {
    EXPECT_EQ(expired, model::kNumJoints) << "every board in its watchdog's hold";
    EXPECT_EQ(loop->node().state(), NodeState::kStopping);
    EXPECT_EQ(loop->node().stop_cause(), StopCause::kControllerFault);
    EXPECT_NE(loop->controller().command().faults & control::kFaultInvalidJoint, 0u);
    // The host's stop: seen at its first read after the burst, N + 1 = 21 ticks later.
    EXPECT_NEAR(o.stop_s, (n + 21) * kPeriod, 2.5 * kPeriod);
    EXPECT_TRUE(joint_boards_hold(*loop));
    EXPECT_EQ(loop->node().interface().shutdown_unheld_joints(), 0u);
  }
  expect_standing_on_the_left_foot(*loop, o);
}

INSTANTIATE_TEST_SUITE_P(Bursts, CanLoopOverrun, ::testing::Values(5, 15, 20, 21, 25, 50));

}  // namespace
}  // namespace icub::hil
