// The controller's documented reactions to a step that goes wrong (docs/decisions.md
// "Controller", control::StepConfig, control::SwingConfig), in closed loop with the simulator.
// From one snapshot of the paper's set-up (one-foot balance on the left foot for 1.35 s), a
// lateral push on the chest toward -y, and the right foot's F/T reading tampered with in the
// SensorState the controller gets (the simulator is never touched):
// - EarlyContactIsTakenAsAStumble: 50 N of contact at 18-24% of T, the foot in the air (before
//   min_swing_fraction x T): the phase stays kStep, the real touchdown is taken, it recovers.
// - LateContactIsFoundByTheSlowDescent: no contact for 100 ms after the foot really lands
//   (within max_late_s): past T the swing reference descends at late_descent_mps, touchdown when
//   the F/T shows contact, it recovers.
// - AStepThatNeverTouchesDownStopsSafely: no contact at all after the trigger:
//   kFaultStepTimeout and the safe stop at T + max_late_s after the trigger (within 2 ticks),
//   never zero torque.
// - AnUnreachableTargetIsClampedAndStepped: a 3.5 J0 push: the target is clamped (step_clamped)
//   to at most max_step_length_m from the stance foot and the foot lands there; whether the robot
//   then falls is printed, not asserted.
// Every tick of every run: torques finite and within the model's torque limits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/sil/sim_truth.hpp"
#include "model/foot_geometry.hpp"
#include "sim/fall_detector.hpp"

namespace icub::hil {
namespace {

using control::Phase;
constexpr int kRight = static_cast<int>(model::Foot::kRight);

// Times the tamper sees, s (< 0: not yet).
struct Now {
  double since_trigger_s = -1.0;
  double since_true_contact_s = -1.0;  // the right foot's first true ground contact
};

// One run after the push; times are the ticks' (simulator) times, s.
struct Outcome {
  double trigger_s = -1.0, true_contact_s = -1.0, touchdown_s = -1.0, safe_stop_s = -1.0;
  double est_contact_in_step_s = -1.0;  // first kStep tick with the estimator's right contact on
  double fall_s = -1.0;
  std::string fall_reason = "none";
  std::vector<std::pair<double, Phase>> phases;          // transitions after the push
  std::vector<std::pair<double, double>> swing_ref_z_m;  // (phase time, reference z) in kStep
  std::uint32_t faults = 0, stop_faults = 0;  // at the end, at the safe stop's first tick
  double icp_margin_at_touchdown_m = 0.0;     // true ICP inside both feet (< 0: outside)
  double max_fz_right_in_step_N = 0.0;        // true ground force on the swing foot in kStep
  Phase final_phase = Phase::kStartup;
  int bad_torque_ticks = 0;        // non-finite or beyond the limit
  int zero_torque_stop_ticks = 0;  // safe-stop ticks with every |tau| < 0.1 N m
  bool clamped = false;            // the final target (last kStep tick)
  double max_target_length_m = 0.0, landed_length_m = -1.0, landing_error_m = -1.0;
  double rest_speed_mps = -1.0, rest_margin_m = -1.0;  // touchdown + 2 s
  bool recovered() const {
    return fall_s < 0.0 && safe_stop_s < 0.0 && rest_speed_mps >= 0.0 && rest_speed_mps < 0.01 &&
           rest_margin_m > 0.0 && final_phase == Phase::kTwoFeetBalance;
  }
  std::string summary() const {
    auto rel = [&](double t) { return t >= 0.0 ? t - trigger_s : -1.0; };
    char b[640];
    std::snprintf(b, sizeof b,
                  "trigger %.3f s; since it: true contact %+.3f, estimated contact in kStep %+.3f, "
                  "touchdown %+.3f, safe stop %+.3f, fall %+.3f (%s) s; faults 0x%x (0x%x at the "
                  "stop); final %s; ICP margin at touchdown %.4f m; max true swing fz %.1f N; "
                  "target %.3f m (clamped %d), landed %.3f m, error %.4f m; at touchdown + 2 s: "
                  "%.4f m/s, CoM margin %.4f m; bad torque ticks %d, zero-torque stop ticks %d\n",
                  trigger_s, rel(true_contact_s), rel(est_contact_in_step_s), rel(touchdown_s),
                  rel(safe_stop_s), rel(fall_s), fall_reason.c_str(), faults, stop_faults,
                  control::phase_name(final_phase), icp_margin_at_touchdown_m,
                  max_fz_right_in_step_N, max_target_length_m, clamped, landed_length_m,
                  landing_error_m, rest_speed_mps, rest_margin_m, bad_torque_ticks,
                  zero_torque_stop_ticks);
    std::string s = std::string(b) + "  phases:";
    for (const auto& [t, p] : phases) {
      std::snprintf(b, sizeof b, " %s@%+.3f", control::phase_name(p), rel(t));
      s += b;
    }
    return s + "\n";
  }
};

// The right F/T as it reads with the foot loaded by normal_N at the sole origin's contact point
// (sole z, on top of the real reading): the estimator then sees that normal force there.
void add_contact(control::SensorState& s, const Truth& truth, double normal_N) {
  const model::Se3& X_WS = model::frame_pose(truth.data, model::Frame::kRightFootFt);
  const model::Se3& X_WSole = model::frame_pose(truth.data, model::Frame::kRightSole);
  const model::Vec3 p_WC = X_WSole.act(model::Vec3(0.0, 0.0, -model::kSoleAboveContactPlane_m));
  const model::Vec3 f_S = X_WS.R.transpose() * X_WSole.R * model::Vec3(0.0, 0.0, normal_N);
  const model::Vec3 p_SC = X_WS.R.transpose() * (p_WC - X_WS.p);
  s.foot_ft[kRight].force_N += f_S;
  s.foot_ft[kRight].torque_Nm += p_SC.cross(f_S);
}
// A zero wrench: the estimator sees the foot's weight removed, about 3.7 N, no contact.
void no_contact(control::SensorState& s) {
  s.foot_ft[kRight].force_N.setZero();
  s.foot_ft[kRight].torque_Nm.setZero();
}

class StepReactions : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    experiment_ = std::make_unique<PushExperiment>(
        load_push_experiment(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml"));
    setup_ = std::make_unique<PushRunner>(*experiment_);
    setup_ok_ = setup_->run_setup(nullptr, nullptr);
  }
  void SetUp() override { ASSERT_TRUE(setup_ok_) << "the set-up to one-foot balance failed"; }

  static const control::StepConfig& step_config() {
    return setup_->loop().controller().config().step;
  }
  static double j0_Ns() { return setup_->bounds(experiment_->pushes[0].direction_xy).j0_Ns; }

  // From a copy of the snapshot: pushes now with impulse_Ns and runs (tamper(state, now, truth)
  // each tick) until touchdown + 2 s, a fall or the safe stop (+ 0.5 s), or 8 s.
  template <class Tamper>
  static Outcome run(double impulse_Ns, Tamper tamper) {
    const PushExperiment& e = *experiment_;
    auto loop = std::make_unique<InProcessLoop>(setup_->loop());
    auto truth = std::make_unique<Truth>();
    const model::Model& model = model::icub_model();
    const double dt = loop->controller().config().period_s;
    const model::Vec3 d(e.pushes[0].direction_xy[0], e.pushes[0].direction_xy[1], 0.0);
    const sim::Push push{.body = e.pushes[0].body,
                         .p_BPoint = e.pushes[0].point_m,
                         .direction_W = d.normalized(),
                         .force_N = impulse_Ns / e.pushes[0].duration_s,
                         .start_s = loop->sim().state().time_s,
                         .duration_s = e.pushes[0].duration_s};
    EXPECT_TRUE(loop->sim().add_push(push));
    Outcome o;
    Phase last = loop->controller().phase();
    for (;;) {
      const double t = loop->sim().state().time_s;
      if (t > push.start_s + 8.0) break;
      if (o.fall_s >= 0.0 && t > o.fall_s + 0.5) break;
      if (o.safe_stop_s >= 0.0 && t > o.safe_stop_s + 0.5) break;
      update_truth(loop->sim(), *truth);
      if (o.touchdown_s >= 0.0 && t + 0.5 * dt >= o.touchdown_s + 2.0) {
        o.rest_speed_mps = truth->data.v_WCom.head<2>().norm();
        o.rest_margin_m = margin_two_feet(*truth, truth->data.p_WCom.head<2>());
        break;
      }
      if (o.fall_s < 0.0) {
        const sim::FallStatus f =
            sim::detect_fall(loop->sim().model(), truth->data, e.scenario.fall);
        if (f.fallen) {
          o.fall_s = t;
          o.fall_reason = sim::to_string(f.reason);
        }
      }
      double fz_right = 0.0;
      for (int k = 4; k < 8; ++k) fz_right += loop->sim().state().contacts[k].force_W.z();
      if (o.trigger_s >= 0.0 && o.true_contact_s < 0.0 && fz_right > 1.0) o.true_contact_s = t;
      const Now now{o.trigger_s >= 0.0 ? t - o.trigger_s : -1.0,
                    o.true_contact_s >= 0.0 ? t - o.true_contact_s : -1.0};
      const Truth& tr = *truth;
      const control::Command& cmd =
          loop->step([&](control::SensorState& s) { tamper(s, now, tr); });
      const control::Controller& c = loop->controller();
      const control::ControllerDiagnostics& diag = c.diagnostics();
      if (cmd.phase != last) o.phases.emplace_back(t, cmd.phase);
      last = cmd.phase;
      o.final_phase = cmd.phase;
      o.faults = cmd.faults;
      for (int j = 0; j < model::kNumJoints; ++j) {
        if (!std::isfinite(cmd.tau_Nm[j]) ||
            std::abs(cmd.tau_Nm[j]) > model.torque_limit_Nm[j] * (1.0 + 1e-12)) {
          ++o.bad_torque_ticks;
          break;
        }
      }
      const Eigen::Vector2d left = model::frame_pose(c.data(), model::Frame::kLeftSole).p.head<2>();
      if (cmd.phase == Phase::kStep) {
        if (o.trigger_s < 0.0) o.trigger_s = t;
        o.swing_ref_z_m.emplace_back(diag.phase_time_s, diag.p_WSwing_ref.z());
        if (c.estimate().feet[kRight].in_contact && o.est_contact_in_step_s < 0.0) {
          o.est_contact_in_step_s = t;
        }
        o.clamped = diag.step_clamped;
        o.max_fz_right_in_step_N = std::max(o.max_fz_right_in_step_N, fz_right);
        o.max_target_length_m = std::max(o.max_target_length_m, (diag.step_target_W - left).norm());
      }
      if (cmd.phase == Phase::kTouchdown && o.touchdown_s < 0.0) {
        o.touchdown_s = t;
        const Eigen::Vector2d landed =
            model::frame_pose(tr.data, model::Frame::kRightSole).p.head<2>();
        o.landed_length_m =
            (landed - model::frame_pose(tr.data, model::Frame::kLeftSole).p.head<2>()).norm();
        o.landing_error_m = (landed - diag.step_target_W).norm();
        o.icp_margin_at_touchdown_m = icp_margin_two_feet(tr);
      }
      if (cmd.phase == Phase::kSafeStop) {
        if (o.safe_stop_s < 0.0) {
          o.safe_stop_s = t;
          o.stop_faults = cmd.faults;
        }
        if (cmd.tau_Nm.cwiseAbs().maxCoeff() < 0.1) ++o.zero_torque_stop_ticks;
      }
    }
    std::printf("%s", o.summary().c_str());
    return o;
  }

  static std::unique_ptr<PushExperiment> experiment_;
  static std::unique_ptr<PushRunner> setup_;
  static bool setup_ok_;
};
std::unique_ptr<PushExperiment> StepReactions::experiment_;
std::unique_ptr<PushRunner> StepReactions::setup_;
bool StepReactions::setup_ok_ = false;

TEST_F(StepReactions, EarlyContactIsTakenAsAStumble) {
  const double T = step_config().swing.step_time_s;
  const Outcome o =
      run(setup_->default_impulse_Ns(), [&](control::SensorState& s, Now n, const Truth& truth) {
        if (n.since_trigger_s >= 0.18 * T && n.since_trigger_s < 0.24 * T)
          add_contact(s, truth, 50.0);
      });
  ASSERT_GE(o.trigger_s, 0.0);
  // The fake contact reached the controller before min_swing_fraction x T, the foot in the air.
  EXPECT_NEAR(o.est_contact_in_step_s - o.trigger_s, 0.18 * T, 2e-3);
  EXPECT_LT(0.24 * T, step_config().min_swing_fraction * T);
  EXPECT_GT(o.true_contact_s - o.trigger_s, 0.24 * T);
  // Ignored: kStep without a break until the real touchdown, the swing going on (the
  // reference's apex after the fake contact), then the normal touchdown.
  ASSERT_GE(o.phases.size(), 2u);
  EXPECT_EQ(o.phases[0].second, Phase::kStep);
  EXPECT_EQ(o.phases[1].second, Phase::kTouchdown);
  ASSERT_FALSE(o.swing_ref_z_m.empty());
  EXPECT_GT(std::max_element(o.swing_ref_z_m.begin(), o.swing_ref_z_m.end(),
                             [](const auto& a, const auto& b) { return a.second < b.second; })
                ->first,
            0.24 * T);
  ASSERT_GE(o.touchdown_s, 0.0);
  EXPECT_GE(o.touchdown_s, o.true_contact_s);
  EXPECT_LT(o.touchdown_s - o.true_contact_s, 0.02);
  EXPECT_LT(o.landing_error_m, 0.01);
  EXPECT_EQ(o.faults & control::kFaultStepTimeout, 0u);
  EXPECT_TRUE(o.recovered()) << o.summary();
  EXPECT_EQ(o.bad_torque_ticks, 0);
}

TEST_F(StepReactions, LateContactIsFoundByTheSlowDescent) {
  const control::StepConfig& sc = step_config();
  const double T = sc.swing.step_time_s, mask_s = 0.1;
  const Outcome o =
      run(setup_->default_impulse_Ns(), [&](control::SensorState& s, Now n, const Truth&) {
        if (n.since_true_contact_s >= 0.0 && n.since_true_contact_s < mask_s) no_contact(s);
      });
  ASSERT_GE(o.trigger_s, 0.0);
  ASSERT_GE(o.true_contact_s, 0.0);
  // Past T the reference descends every tick, at late_descent_mps once its 50 ms ramp is over.
  bool descending = true;
  double z_prev = 1e9;
  std::pair<double, double> ramped{-1.0, 0.0};
  for (const auto& [tp, z] : o.swing_ref_z_m) {
    if (tp < T) continue;
    descending = descending && z < z_prev;
    z_prev = z;
    if (ramped.first < 0.0 && tp >= T + 0.055) ramped = {tp, z};
  }
  EXPECT_TRUE(descending);
  ASSERT_GT(ramped.first, 0.0) << "no kStep tick 55 ms past T: " << o.summary();
  const double slope_mps = (ramped.second - z_prev) / (o.swing_ref_z_m.back().first - ramped.first);
  EXPECT_NEAR(slope_mps, sc.swing.late_descent_mps, 0.02 * sc.swing.late_descent_mps);
  // The normal touchdown as soon as the F/T shows contact, before the time-out.
  ASSERT_GE(o.touchdown_s, 0.0);
  EXPECT_GE(o.touchdown_s, o.true_contact_s + mask_s - 1e-9);
  EXPECT_LT(o.touchdown_s, o.true_contact_s + mask_s + 0.01);
  EXPECT_LT(o.touchdown_s - o.trigger_s, T + sc.max_late_s);
  EXPECT_EQ(o.faults & control::kFaultStepTimeout, 0u);
  EXPECT_EQ(o.bad_torque_ticks, 0);
  // The documented reaction ends with the robot recovered (with the paper's push the foot is
  // down 1 ms after T; before the touchdown settle and the 0.05 s load ramp it fell from 70 ms).
  EXPECT_TRUE(o.recovered()) << o.summary();
}

TEST_F(StepReactions, AStepThatNeverTouchesDownStopsSafely) {
  const control::StepConfig& sc = step_config();
  const Outcome o =
      run(setup_->default_impulse_Ns(), [&](control::SensorState& s, Now n, const Truth&) {
        if (n.since_trigger_s >= 0.0) no_contact(s);
      });
  ASSERT_GE(o.trigger_s, 0.0);
  EXPECT_LT(o.touchdown_s, 0.0);
  ASSERT_GE(o.safe_stop_s, 0.0);
  // Straight from kStep, for the time-out (not a fall), at T + max_late_s.
  EXPECT_EQ(o.stop_faults, control::kFaultStepTimeout) << o.summary();
  EXPECT_NE(o.faults & control::kFaultStepTimeout, 0u);
  EXPECT_NEAR(o.safe_stop_s - o.trigger_s, sc.swing.step_time_s + sc.max_late_s, 2e-3 + 1e-9);
  EXPECT_EQ(o.final_phase, Phase::kSafeStop);
  ASSERT_GE(o.phases.size(), 2u);
  EXPECT_EQ(o.phases[o.phases.size() - 2].second, Phase::kStep);
  EXPECT_EQ(o.zero_torque_stop_ticks, 0);  // position hold, never zero torque
  EXPECT_EQ(o.bad_torque_ticks, 0);
}

TEST_F(StepReactions, AnUnreachableTargetIsClampedAndStepped) {
  const control::StepLimits& limits = step_config().limits;
  const Outcome o = run(3.5 * j0_Ns(), [](control::SensorState&, Now, const Truth&) {});
  ASSERT_GE(o.trigger_s, 0.0);
  EXPECT_TRUE(o.clamped);
  EXPECT_LE(o.max_target_length_m, limits.max_step_length_m + 1e-3);
  ASSERT_GE(o.touchdown_s, 0.0) << "the step was not taken: " << o.summary();
  EXPECT_LE(o.landed_length_m, limits.max_step_length_m + 0.01);
  EXPECT_LT(o.landing_error_m, 0.02);
  EXPECT_EQ(o.bad_torque_ticks, 0);
  std::printf("3.5 J0: %s\n", o.recovered() ? "recovered" : "not recovered (reported only)");
}

}  // namespace
}  // namespace icub::hil
