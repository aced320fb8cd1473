// Several steps in closed loop (in process, sensor noise on; judged from the simulator's truth): a
// forward push after whose first step the ICP leaves the feet again is recovered by a second step
// with the other foot, each step recorded (trigger, stance, target, touchdown, the plan's verdict)
// and listed in the summary, without heap allocation; a push no plan of three steps captures is
// stepped as a best effort and reported not capturable, its bound below the ICP's excess.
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

TEST(MultiStep, AForwardPushOneStepDoesNotHoldIsRecoveredByASecondStep) {
  const PushExperiment e = forward_push(15.0);
  auto runner = std::make_unique<PushRunner>(e);
  PushResult r;
  std::size_t allocations = 0;
  {
    const testing::AllocationGuard guard;
    ASSERT_TRUE(runner->run_setup(nullptr, nullptr));
    r = runner->run_push(e.pushes[0].impulse_Ns, e.pushes[0].direction_xy, nullptr, nullptr);
    allocations = guard.count();
  }
  const std::string summary = format_push_result(e, r);
  std::printf("%s", summary.c_str());
  ASSERT_EQ(r.num_steps, 2);
  const StepRecord& first = r.steps[0];
  const StepRecord& second = r.steps[1];
  EXPECT_EQ(first.stance, model::Foot::kLeft);
  EXPECT_EQ(second.stance, model::Foot::kRight);  // the other foot steps
  ASSERT_GE(first.touchdown_s, 0.0);
  ASSERT_GE(second.touchdown_s, 0.0);
  EXPECT_GE(second.trigger_s,
            first.touchdown_s + control::StepConfig{}.two_feet.min_double_support_s - 1e-9);
  EXPECT_GT(second.target_W.x(), first.target_W.x() + 0.1);  // further forward
  EXPECT_GT(second.icp_margin_m, 0.0);
  EXPECT_DOUBLE_EQ(r.last_touchdown_s, second.touchdown_s);
  EXPECT_TRUE(r.recovered) << recovery_failure_names(r.recovery_failures);
  EXPECT_NE(summary.find("  steps: 2\n    1: trigger"), std::string::npos);
  EXPECT_NE(summary.find("    2: trigger"), std::string::npos);
  if (testing::kAllocationCountingAvailable) {
    EXPECT_EQ(allocations, 0u);
  }
  // Without steps from two feet (after a touchdown) the same push falls after the first step.
  PushExperiment one = e;
  one.controller.step.two_feet.enabled = false;
  const PushResult o = run_push_experiment(one, nullptr, nullptr);
  EXPECT_EQ(o.num_steps, 1);
  EXPECT_FALSE(o.recovered);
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

}  // namespace
}  // namespace icub::hil
