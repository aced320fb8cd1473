// Several steps in closed loop (in process, sensor noise on, the joints' velocity limits enforced;
// judged from the simulator's truth): a forward push 1 s after the paper experiment's touchdown is
// recovered by a step with the other foot (balancing alone falls), each step recorded (trigger,
// stance, target, touchdown, the plan's verdict) and listed in the summary, without heap
// allocation; a push no plan of three steps captures is
// stepped as a best effort and reported not capturable, its bound below the ICP's excess; a push
// toward the stance foot's outer side, where no step moves the support, is balanced without a
// step up to 4.5 N s (1.6x the narrow rectangle's J0), and beyond what balancing takes no step
// is tried either.
#include <array>
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "control/step_plan.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/push_runner.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

// The paper's set-up on the left foot, a forward push at T 0.3 s.
PushExperiment forward_push(double impulse_Ns) {
  PushExperiment e;
  e.pushes[0].j0_fraction = 0.0;
  e.pushes[0].impulse_Ns = impulse_Ns;
  e.pushes[0].direction_xy = {1.0, 0.0};
  e.step_time_s = 0.3;
  e.max_duration_s = 20.0;
  return e;
}

// The paper's push, then 1 s after its touchdown a forward one on two feet, T 0.3 s.
PushExperiment second_push_forward(double impulse_Ns) {
  PushExperiment e;
  e.push_list = true;
  ExperimentPush second;
  second.timing = PushTiming::kAfterTouchdown;
  second.event = 1;
  second.delay_s = 1.0;
  second.j0_fraction = 0.0;
  second.impulse_Ns = impulse_Ns;
  second.direction_xy = {1.0, 0.0};
  e.pushes.push_back(second);
  e.step_time_s = 0.3;
  e.max_duration_s = 20.0;
  return e;
}

TEST(MultiStep, ASecondPushAfterATouchdownIsRecoveredByAStepWithTheOtherFoot) {
  const PushExperiment e = second_push_forward(11.0);
  auto runner = std::make_unique<PushRunner>(e);
  PushResult r;
  std::size_t allocations = 0;
  {
    const testing::AllocationGuard guard;
    ASSERT_TRUE(runner->run_setup(nullptr, nullptr));
    r = runner->run_push(runner->default_impulse_Ns(), e.pushes[0].direction_xy, nullptr, nullptr);
    allocations = guard.count();
  }
  const std::string summary = format_push_result(e, r);
  std::printf("%s", summary.c_str());
  ASSERT_EQ(r.pushes_applied, 2);
  ASSERT_EQ(r.num_steps, 2);
  const StepRecord& first = r.steps[0];
  const StepRecord& second = r.steps[1];
  EXPECT_EQ(first.stance, model::Foot::kLeft);
  EXPECT_EQ(second.stance, model::Foot::kRight);  // the other foot steps
  ASSERT_GE(first.touchdown_s, 0.0);
  ASSERT_GE(second.touchdown_s, 0.0);
  EXPECT_GT(second.trigger_s, r.pushes[1].start_s);  // the second push made the second step
  EXPECT_GT(second.icp_excess_m, 0.0);
  EXPECT_GE(second.steps_to_capture, 1);
  EXPECT_GT(second.target_W.x(), first.target_W.x() + 0.1);  // forward
  EXPECT_LT(second.landing_error_m, 0.01);
  EXPECT_GT(second.icp_margin_m, 0.0);
  EXPECT_DOUBLE_EQ(r.last_touchdown_s, second.touchdown_s);
  EXPECT_TRUE(r.recovered) << recovery_failure_names(r.recovery_failures);
  EXPECT_NE(summary.find("  steps: 2\n    1: trigger"), std::string::npos);
  EXPECT_NE(summary.find("    2: trigger"), std::string::npos);
  if (testing::kAllocationCountingAvailable) {
    EXPECT_EQ(allocations, 0u);
  }
  // Without steps from two feet the second push is left to balancing alone: it falls.
  PushExperiment one = e;
  one.controller.step.two_feet.enabled = false;
  const PushResult o = run_push_experiment(one, nullptr, nullptr);
  EXPECT_EQ(o.pushes_applied, 2);
  EXPECT_EQ(o.num_steps, 1);
  EXPECT_FALSE(o.recovered);
}

// 1 s after the paper experiment's touchdown, on its wide stance, a push of 0.8 of the strategy's
// bound for that support (`bound_fraction`, J1 where a step gains, else J0) in each of four
// directions: recovered, a step only where the plan takes one. At T 0.55 s 0.8 J1 lies within
// balancing alone's bound, and no step is taken; at T 0.3 s forward it does not, and a step goes.
PushExperiment second_push_of_the_bound(std::array<double, 2> d, double step_time_s) {
  PushExperiment e = second_push_forward(0.0);
  e.pushes[1].impulse_Ns = 0.0;
  e.pushes[1].bound_fraction = 0.8;
  e.pushes[1].direction_xy = d;
  e.step_time_s = step_time_s;
  return e;
}

TEST(MultiStep, SecondPushesOfEightTenthsOfTheSupportsBoundAreRecovered) {
  for (const std::array<double, 2> d :
       {std::array<double, 2>{1.0, 0.0}, {-1.0, 0.0}, {0.0, -1.0}, {0.0, 1.0}}) {
    const PushExperiment e = second_push_of_the_bound(d, 0.55);
    const PushResult r = run_push_experiment(e, nullptr, nullptr);
    const std::string summary = format_push_result(e, r);
    SCOPED_TRACE(summary);
    const AppliedPush& p = r.pushes[1];
    ASSERT_TRUE(p.applied);
    EXPECT_EQ(p.feet, 3);  // on both feet
    EXPECT_GT(p.strategy_bound_Ns, p.support_j0_Ns - 1e-9);
    EXPECT_NEAR(p.impulse_Ns, 0.8 * p.strategy_bound_Ns, 1e-9);
    EXPECT_NE(summary.find("the strategy's bound"), std::string::npos);
    EXPECT_TRUE(r.recovered) << recovery_failure_names(r.recovery_failures);
    EXPECT_EQ(r.num_steps, 1);  // within balancing alone's bound: no second step
  }
  const PushExperiment fast = second_push_of_the_bound({1.0, 0.0}, 0.3);
  const PushResult r = run_push_experiment(fast, nullptr, nullptr);
  std::printf("%s", format_push_result(fast, r).c_str());
  EXPECT_GT(r.pushes[1].impulse_Ns, r.pushes[1].support_j0_Ns);  // beyond balancing alone
  EXPECT_GE(r.num_steps, 2);
  EXPECT_TRUE(r.recovered) << recovery_failure_names(r.recovery_failures);
}

TEST(MultiStep, APushNoPlanCapturesIsSteppedAsABestEffortAndReported) {
  const PushExperiment e = forward_push(16.0);
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  const std::string summary = format_push_result(e, r);
  std::printf("%s", summary.c_str());
  ASSERT_GE(r.num_steps, 1);
  const StepRecord* beyond = nullptr;
  for (int i = 0; i < r.num_steps; ++i) {
    if (r.steps[static_cast<std::size_t>(i)].steps_to_capture == 0) {
      beyond = &r.steps[static_cast<std::size_t>(i)];
      break;
    }
  }
  ASSERT_NE(beyond, nullptr);
  EXPECT_GT(beyond->icp_excess_m, beyond->capturable_m);
  EXPECT_GT(beyond->capturable_m, 0.0);
  EXPECT_NE(summary.find("not capturable: ICP"), std::string::npos);
  EXPECT_FALSE(r.recovered);
}

TEST(MultiStep, TowardTheStanceFootsOuterSideNoStepAndBalancingAloneTakesFourAndAHalfNs) {
  for (const model::Foot stance : {model::Foot::kLeft, model::Foot::kRight}) {
    SCOPED_TRACE(stance == model::Foot::kLeft ? "on the left foot" : "on the right foot");
    const double outward = stance == model::Foot::kLeft ? 1.0 : -1.0;
    for (const double impulse_Ns : {4.5, 6.5}) {
      SCOPED_TRACE(impulse_Ns);
      PushExperiment e;
      e.stance = stance;
      e.pushes[0].j0_fraction = 0.0;
      e.pushes[0].impulse_Ns = impulse_Ns;
      e.pushes[0].direction_xy = {0.0, outward};
      const PushResult r = run_push_experiment(e, nullptr, nullptr);
      ASSERT_TRUE(r.push_applied);
      EXPECT_FALSE(r.triggered) << "a step toward the stance foot's outer side";
      EXPECT_EQ(r.num_steps, 0);
      // The bound with the one-foot rectangle's widened outer side.
      EXPECT_GT(r.j0_Ns, 5.0);
      if (impulse_Ns < r.j0_Ns) {
        EXPECT_TRUE(r.recovered);
      } else {
        EXPECT_FALSE(r.recovered);  // beyond balancing alone: it falls, and no step was tried
      }
    }
  }
}

}  // namespace
}  // namespace icub::hil
