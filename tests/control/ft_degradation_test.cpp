// The controller's degradation when a foot F/T becomes unusable during the paper's push
// experiment (docs/FAULTS.md), in closed loop with the simulator: from one snapshot of the set-up
// (one-foot balance on the left foot), the experiment's lateral push, and the F/T flagged invalid
// and stale in the SensorState from the tick after the trigger on (or later into the swing),
// never back. Without a measured CoP the placement is the LIP re-predicted every tick, the right
// foot's touchdown is taken from kinematics at the step time, and the robot recovers on two feet
// with Command::degraded set and no safe stop. Label sim (seconds of simulated time).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/sil/sim_truth.hpp"
#include "sim/fall_detector.hpp"

namespace icub::control {
namespace {

struct Outcome {
  double trigger_s = -1.0, touchdown_s = -1.0, fall_s = -1.0, safe_stop_s = -1.0;
  std::uint32_t degraded_seen = 0, faults = 0;
  Phase final_phase = Phase::kStartup;
  int bad_torque_ticks = 0;
  bool recovered() const {
    return fall_s < 0.0 && safe_stop_s < 0.0 && touchdown_s > 0.0 &&
           final_phase == Phase::kTwoFeetBalance;
  }
};

class FtDegradation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    experiment_ = std::make_unique<hil::PushExperiment>(hil::load_push_experiment(
        std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml"));
    setup_ = std::make_unique<hil::PushRunner>(*experiment_);
    setup_ok_ = setup_->run_setup(nullptr, nullptr);
  }
  void SetUp() override { ASSERT_TRUE(setup_ok_) << "the set-up to one-foot balance failed"; }

  // feet: bit f = foot f's F/T lost from `from_s` after the trigger. Runs until touchdown + 2 s
  // (the robot then back in two-feet balance), a fall or the safe stop.
  static Outcome run(unsigned feet, double from_s) {
    const hil::PushExperiment& e = *experiment_;
    auto loop = std::make_unique<hil::InProcessLoop>(setup_->loop());
    auto truth = std::make_unique<hil::Truth>();
    const model::Model& model = model::icub_model();
    const model::Vec3 d(e.pushes[0].direction_xy[0], e.pushes[0].direction_xy[1], 0.0);
    const sim::Push push{.body = e.pushes[0].body,
                         .p_BPoint = e.pushes[0].point_m,
                         .direction_W = d.normalized(),
                         .force_N = setup_->default_impulse_Ns() / e.pushes[0].duration_s,
                         .start_s = loop->sim().state().time_s,
                         .duration_s = e.pushes[0].duration_s};
    EXPECT_TRUE(loop->sim().add_push(push));
    Outcome o;
    for (;;) {
      const double t = loop->sim().state().time_s;
      if (t > push.start_s + 8.0 || (o.touchdown_s > 0.0 && t > o.touchdown_s + 2.0)) break;
      if (o.fall_s >= 0.0 || o.safe_stop_s >= 0.0) break;
      hil::update_truth(loop->sim(), *truth);
      if (sim::detect_fall(loop->sim().model(), truth->data, e.scenario.fall).fallen) o.fall_s = t;
      const bool lost = o.trigger_s >= 0.0 && t - o.trigger_s >= from_s;
      const Command& cmd = loop->step([&](SensorState& s) {
        if (!lost) return;
        for (int f = 0; f < 2; ++f) {
          if ((feet >> f) & 1u) {
            s.foot_ft[f].status.valid = false;
            s.foot_ft[f].status.age_s = t - o.trigger_s - from_s + 0.011;
          }
        }
      });
      for (int j = 0; j < model::kNumJoints; ++j) {
        if (!std::isfinite(cmd.tau_Nm[j]) ||
            std::abs(cmd.tau_Nm[j]) > model.torque_limit_Nm[j] * (1.0 + 1e-12)) {
          ++o.bad_torque_ticks;
          break;
        }
      }
      if (cmd.phase == Phase::kStep && o.trigger_s < 0.0) o.trigger_s = t;
      if (cmd.phase == Phase::kTouchdown && o.touchdown_s < 0.0) o.touchdown_s = t;
      if (cmd.phase == Phase::kSafeStop && o.safe_stop_s < 0.0) o.safe_stop_s = t;
      o.degraded_seen |= cmd.degraded;
      o.faults = cmd.faults;
      o.final_phase = cmd.phase;
    }
    std::printf(
        "[ft-degradation] feet 0x%x lost %.2f s after the trigger: touchdown %+.3f s after it, "
        "degraded 0x%x, faults 0x%x, fall %d, safe stop %d, final %s\n",
        feet, from_s, o.touchdown_s - o.trigger_s, o.degraded_seen, o.faults, o.fall_s >= 0.0,
        o.safe_stop_s >= 0.0, phase_name(o.final_phase));
    return o;
  }

  static std::unique_ptr<hil::PushExperiment> experiment_;
  static std::unique_ptr<hil::PushRunner> setup_;
  static bool setup_ok_;
};
std::unique_ptr<hil::PushExperiment> FtDegradation::experiment_;
std::unique_ptr<hil::PushRunner> FtDegradation::setup_;
bool FtDegradation::setup_ok_ = false;

TEST_F(FtDegradation, RightFtLostInTheSwingStepsOnLipAndTouchesDownFromKinematics) {
  const double T = setup_->loop().controller().config().step.swing.step_time_s;
  for (const double from : {0.0, 0.1, 0.3}) {
    SCOPED_TRACE(from);
    const Outcome o = run(0b10u, from);
    EXPECT_TRUE(o.recovered());
    EXPECT_EQ(o.degraded_seen, kDegradedRightFt | kDegradedPlacementLip);
    EXPECT_EQ(o.faults & kFaultStepTimeout, 0u);
    EXPECT_NEAR(o.touchdown_s - o.trigger_s, T, 2e-3) << "kinematic touchdown at T";
    EXPECT_EQ(o.bad_torque_ticks, 0);
  }
}

TEST_F(FtDegradation, LeftOrBothFtsLostAtTheTriggerStillRecover) {
  for (const unsigned feet : {0b01u, 0b11u}) {
    SCOPED_TRACE(feet);
    const Outcome o = run(feet, 0.0);
    EXPECT_TRUE(o.recovered());
    EXPECT_TRUE(o.degraded_seen & kDegradedPlacementLip);
    EXPECT_EQ(o.bad_torque_ticks, 0);
  }
}

}  // namespace
}  // namespace icub::control
