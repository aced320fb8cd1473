// The step time chosen per step (control::StepConfig::adaptive_step_time) in the paper's set-up:
// a lateral push the nominal 0.55 s step falls at is recovered with a shorter step (shortened in
// the swing, the push still under way at the trigger), a forward one too; no heap over the run.
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "control/controller.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/push_recovery_command.hpp"
#include "hil/experiments/push_runner.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

PushExperiment pushed(double impulse_Ns, std::array<double, 2> direction, bool adaptive) {
  PushExperiment e =
      load_push_experiment(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml");
  e.pushes[0].j0_fraction = 0.0;
  e.pushes[0].impulse_Ns = impulse_Ns;
  e.pushes[0].direction_xy = direction;
  e.controller.step.adaptive_step_time = adaptive;
  return e;
}

struct StepRun {
  PushResult result;
  double step_time_s = 0.0;
  control::StepTimeReason reason = control::StepTimeReason::kNominal;
  std::size_t allocations = 0;
};

StepRun run_with(const PushExperiment& e) {
  PushRunner runner(e);
  StepRun out;
  const testing::AllocationGuard guard;
  const bool set_up = runner.run_setup(nullptr, nullptr);
  out.result =
      runner.run_push(runner.default_impulse_Ns(), e.pushes[0].direction_xy, nullptr, nullptr);
  out.allocations = guard.count();
  EXPECT_TRUE(set_up);
  out.step_time_s = runner.loop().controller().diagnostics().step_time_s;
  out.reason = runner.loop().controller().diagnostics().step_time_reason;
  std::printf("%s  step time %.2f s (%s)\n", format_push_result(e, out.result).c_str(),
              out.step_time_s, control::step_time_reason_name(out.reason));
  return out;
}

TEST(AdaptiveStepTime, RecoversLateralPushesTheNominalStepFallsAt) {
  // 12.9 N s toward the swing foot: 1.9 times the one-step bound at 0.55 s.
  const StepRun nominal = run_with(pushed(12.9, {0.0, -1.0}, false));
  ASSERT_TRUE(nominal.result.push_applied);
  EXPECT_FALSE(nominal.result.recovered);
  const StepRun adaptive = run_with(pushed(12.9, {0.0, -1.0}, true));
  ASSERT_TRUE(adaptive.result.push_applied);
  EXPECT_TRUE(adaptive.result.triggered);
  EXPECT_TRUE(adaptive.result.recovered)
      << recovery_failure_names(adaptive.result.recovery_failures);
  EXPECT_EQ(adaptive.reason, control::StepTimeReason::kShortened);
  EXPECT_GE(adaptive.step_time_s, 0.3);
  EXPECT_LT(adaptive.step_time_s, 0.55);
  EXPECT_LT(adaptive.result.touchdown_s - adaptive.result.trigger_s, 0.55);
  if (testing::kAllocationCountingAvailable) {
    EXPECT_EQ(adaptive.allocations, 0u);
  }
}

TEST(AdaptiveStepTime, RecoversAForwardPushTheNominalStepFallsAt) {
  const StepRun nominal = run_with(pushed(13.0, {1.0, 0.0}, false));
  EXPECT_FALSE(nominal.result.recovered);
  const StepRun adaptive = run_with(pushed(13.0, {1.0, 0.0}, true));
  EXPECT_TRUE(adaptive.result.triggered);
  EXPECT_TRUE(adaptive.result.recovered)
      << recovery_failure_names(adaptive.result.recovery_failures);
  EXPECT_LT(adaptive.step_time_s, 0.55);
}

}  // namespace
}  // namespace icub::hil
