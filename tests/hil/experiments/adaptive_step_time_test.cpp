// The step time chosen per step (control::StepConfig::adaptive_step_time) in the paper's set-up:
// a lateral push the nominal 0.55 s step falls at is recovered with a shorter step (shortened in
// the swing, the push still under way at the trigger), a forward one too, and a second push of
// 1 J0 as the swing starts; no heap over the run.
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

namespace icub::hil {
namespace {

// The paper's push, and 1 J0 more toward the swing foot as the swing starts: the refined
// prediction leaves the reachable set, the swing shortens and lands with the ICP well inside the
// feet; at the fixed 0.55 s the foot lands at its largest step with the ICP on the hull's edge and
// the robot falls after the touchdown.
PushExperiment with_a_push_at_the_swings_start(bool adaptive) {
  PushExperiment e =
      load_push_experiment(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml");
  e.push_list = true;
  ExperimentPush more = e.pushes[0];
  more.timing = PushTiming::kAfterTrigger;
  more.event = 1;
  more.delay_s = 0.0;
  more.j0_fraction = 1.0;
  e.pushes.push_back(more);
  e.controller.step.adaptive_step_time = adaptive;
  return e;
}

TEST(AdaptiveStepTime, APushAtTheSwingsStartIsCapturedByTheShortenedStep) {
  const PushExperiment e = with_a_push_at_the_swings_start(true);
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, r).c_str());
  ASSERT_EQ(r.pushes_applied, 2);
  EXPECT_NEAR(r.pushes[1].start_s, r.trigger_s, 2e-3);
  ASSERT_EQ(r.num_steps, 1);
  EXPECT_LT(r.steps[0].step_time_s, 0.5);
  EXPECT_GT(r.icp_margin_at_touchdown_m, 0.02);
  EXPECT_FALSE(r.fall.fallen);
  EXPECT_TRUE(r.recovered) << recovery_failure_names(r.recovery_failures);
  const PushResult fixed =
      run_push_experiment(with_a_push_at_the_swings_start(false), nullptr, nullptr);
  EXPECT_LT(fixed.icp_margin_at_touchdown_m, 0.01);
  EXPECT_FALSE(fixed.recovered);
}

}  // namespace
}  // namespace icub::hil
