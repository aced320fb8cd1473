// The paper's push experiment (hil/experiments/push_experiment.hpp) from its experiment file: one
// foot, a lateral push toward the swing foot 1.35 s later. With FLIP and with LIP, nominal and with
// masses x U[0.9, 1.1]: the trigger fires, the right sole lands within 1 cm of the final target,
// the ICP at touchdown is inside the new support polygon, only the soles touch the ground, and
// the robot is standing (sim/standing.hpp) 3 s after touchdown, the run judged then and at no
// other time (a fall after the old 2 s judgement is seen). The same push with stepping disabled
// falls. Fixed lateral impulses: stepping recovers twice the first one
// balancing alone falls at. Zero heap allocations over a whole recovery run. File errors name the
// field.
#include "hil/experiments/push_experiment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "hil/experiments/push_recovery_command.hpp"
#include "hil/experiments/push_runner.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

PushExperiment paper() {
  return load_push_experiment(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml");
}

void expect_recovered_by_a_step(const PushExperiment& e, const PushResult& r) {
  std::printf("%s", format_push_result(e, r).c_str());
  ASSERT_TRUE(r.push_applied);
  EXPECT_TRUE(r.triggered);
  ASSERT_TRUE(r.touched_down);
  EXPECT_GT(r.trigger_s, r.push_start_s);
  EXPECT_LT(r.landing_error_m, 0.01);
  EXPECT_GT(r.icp_margin_at_touchdown_m, 0.0);
  EXPECT_FALSE(r.fall.fallen) << sim::to_string(r.fall.reason);  // only the soles touched
  EXPECT_LT(r.safe_stop_s, 0.0);
  ASSERT_TRUE(r.judged);
  EXPECT_NEAR(r.judged_at_s, r.touchdown_s + 3.0, 2e-3);
  EXPECT_DOUBLE_EQ(r.last_touchdown_s, r.touchdown_s);
  EXPECT_TRUE(r.standing.standing) << sim::describe_standing(r.standing);
  EXPECT_EQ(r.standing.support, sim::StandingSupport::kTwoFeet);
  EXPECT_LT(r.settle_speed_mps, 0.005);
  EXPECT_GT(r.com_margin_m, 0.0);  // between the feet
  EXPECT_EQ(r.final_phase, control::Phase::kTwoFeetBalance);
  EXPECT_EQ(r.recovery_failures, 0u) << recovery_failure_names(r.recovery_failures);
  EXPECT_TRUE(r.recovered);
}

PushExperiment with_mass_mismatch(PushExperiment e, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.9, 1.1);
  for (double& m : e.scenario.mismatch.mass_scale) m = u(rng);
  return e;
}

TEST(PushExperiment, ThePaperExperimentRecoversWithFlip) {
  const PushExperiment e = paper();
  EXPECT_EQ(e.placement_model, control::PlacementModel::kFlip);
  EXPECT_DOUBLE_EQ(e.pushes[0].delay_s, 1.35);
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  expect_recovered_by_a_step(e, r);
  EXPECT_NEAR(r.push_start_s, r.one_foot_reached_s + 1.35, 2e-3);
  EXPECT_GT(r.impulse_Ns, 1.5 * r.j0_Ns);  // beyond what balancing alone takes
}

// Mirrored: standing on the right foot, the push toward the left: the left foot steps, and the
// figures are the paper experiment's mirror image (sensor noise and the plant's small asymmetries
// aside). At the default 2 cm lowering the swing knee starts its lift within 0.02 rad of straight
// on both sides: the knee guard takes it off straight, docs/decisions.md.
TEST(PushExperiment, TheMirroredExperimentGivesTheSameFigures) {
  const PushExperiment e = paper();
  PushExperiment m = e;
  m.stance = model::Foot::kRight;
  m.pushes[0].direction_xy = {e.pushes[0].direction_xy[0], -e.pushes[0].direction_xy[1]};
  const PushResult a = run_push_experiment(e, nullptr, nullptr);
  const PushResult b = run_push_experiment(m, nullptr, nullptr);
  expect_recovered_by_a_step(e, a);
  expect_recovered_by_a_step(m, b);
  EXPECT_GT(b.landed_W.y(), 0.0);  // the left foot stepped to the left
  EXPECT_NEAR(b.trigger_s - b.push_start_s, a.trigger_s - a.push_start_s, 0.005);
  EXPECT_NEAR(b.step_length_m, a.step_length_m, 0.005);
  EXPECT_LE(b.landing_error_m, 0.003);
  EXPECT_LE(a.landing_error_m, 0.003);
  const Eigen::Vector2d icp_a(a.icp_at_touchdown_W.x(), -a.icp_at_touchdown_W.y());
  EXPECT_LT((b.icp_at_touchdown_W - icp_a).norm(), 0.005);
  EXPECT_NEAR(b.j0_Ns, a.j0_Ns, 1e-3 * a.j0_Ns);
  EXPECT_LT(b.settle_speed_mps, 0.003);
}

// The swing knee through the lift (kLiftSwing), true angles: at lift-off, the most extended, and
// the knee guard's largest weight.
struct SwingKneeThroughTheLift final : control::TickObserver {
  const PushRunner* runner = nullptr;
  int knee = 0;
  double at_liftoff_rad = std::numeric_limits<double>::quiet_NaN();
  double most_extended_rad = -std::numeric_limits<double>::infinity();
  double largest_weight = 0.0;
  void mark(control::TickPhase p) noexcept override {
    if (p != control::TickPhase::kEnd) return;
    const control::Controller& c = runner->loop().controller();
    if (c.command().phase != control::Phase::kLiftSwing) return;
    const double q = runner->loop().sim().state().q[7 + knee];
    if (std::isnan(at_liftoff_rad)) at_liftoff_rad = q;
    most_extended_rad = std::max(most_extended_rad, q);
    largest_weight = std::max(largest_weight, c.diagnostics().knee_guard_weight);
  }
};

SwingKneeThroughTheLift lift_on(model::Foot stance, bool knee_guard, bool& set_up) {
  PushExperiment e = paper();
  e.stance = stance;
  e.controller.knee_guard.enabled = knee_guard;
  auto runner = std::make_unique<PushRunner>(e);
  SwingKneeThroughTheLift knee;
  knee.runner = runner.get();
  knee.knee = model::joint_index(stance == model::Foot::kLeft ? "r_knee" : "l_knee");
  runner->loop().controller().set_tick_observer(&knee);
  set_up = runner->run_setup(nullptr, nullptr);
  runner->loop().controller().set_tick_observer(nullptr);
  return knee;
}

// The knee guard (docs/decisions.md): at the default 2 cm lowering the swing knee lifts off
// within 0.02 rad of straight on either foot; the guard (engaging over 20 ms) takes it off
// straight, at least 0.07 rad from its extension stop all through the lift. Without it, standing on
// the right foot, the knee passes straight into the stop and the set-up ends in the safe stop.
TEST(PushExperiment, TheSwingKneeLiftsOffNearlyStraightAndStaysOffItsStop) {
  const double stop_rad = model::icub_model().q_upper_rad[model::joint_index("l_knee")];
  for (model::Foot stance : {model::Foot::kLeft, model::Foot::kRight}) {
    SCOPED_TRACE(stance == model::Foot::kLeft ? "on the left foot" : "on the right foot");
    bool set_up = false;
    const SwingKneeThroughTheLift k = lift_on(stance, true, set_up);
    std::printf("knee at lift-off %.4f rad, most extended %.4f rad (stop %.4f), guard %.2f\n",
                k.at_liftoff_rad, k.most_extended_rad, stop_rad, k.largest_weight);
    EXPECT_TRUE(set_up);
    EXPECT_GT(k.at_liftoff_rad, -0.02);
    EXPECT_DOUBLE_EQ(k.largest_weight, 1.0);
    EXPECT_LE(k.most_extended_rad, k.at_liftoff_rad + 0.004);
    EXPECT_GE(stop_rad - k.most_extended_rad, 0.07);
  }
  bool set_up = true;
  const SwingKneeThroughTheLift off = lift_on(model::Foot::kRight, false, set_up);
  std::printf("without the guard: most extended %.4f rad\n", off.most_extended_rad);
  EXPECT_GT(off.most_extended_rad, stop_rad - 0.01);
  EXPECT_FALSE(set_up);
}

TEST(PushExperiment, ThePaperExperimentRecoversWithLip) {
  PushExperiment e = paper();
  e.placement_model = control::PlacementModel::kLip;
  expect_recovered_by_a_step(e, run_push_experiment(e, nullptr, nullptr));
}

TEST(PushExperiment, ThePaperExperimentRecoversAtThePapers100Hz) {
  PushExperiment e = paper();
  set_rate(e, 100);  // the plant's period with it
  expect_recovered_by_a_step(e, run_push_experiment(e, nullptr, nullptr));
}

TEST(PushExperiment, RecoversWithMassMismatch) {
  for (control::PlacementModel m :
       {control::PlacementModel::kFlip, control::PlacementModel::kLip}) {
    PushExperiment e = with_mass_mismatch(paper(), 42);
    e.placement_model = m;
    SCOPED_TRACE(m == control::PlacementModel::kFlip ? "FLIP" : "LIP");
    expect_recovered_by_a_step(e, run_push_experiment(e, nullptr, nullptr));
  }
}

TEST(PushExperiment, TheSamePushWithSteppingDisabledFalls) {
  PushExperiment e = paper();
  e.stepping = false;
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, r).c_str());
  EXPECT_TRUE(r.push_applied);
  EXPECT_FALSE(r.triggered);
  // Down: the simulator's fall detector, or the controller's own (its safe stop then holds the
  // tipped robot, which the run follows for a while only).
  EXPECT_TRUE(r.fall.fallen || (r.faults & control::kFaultFall) != 0);
  EXPECT_FALSE(r.recovered);
}

// Fixed lateral impulses, each from the same one-foot snapshot: balancing alone keeps 0.95 J0
// (at 1.0 J0 it stands again only 3.23 s after the push, past the 3 s judgement) and falls at
// 1.1 J0; stepping recovers 1.1, 1.6 and 2.0 J0 at the default T = 0.55 s, and
// 2.2 J0 = 2 x 1.1 J0 at T = 0.5 s (the sweep's 2x ratio; `icub-sil push-sweep` finds the limits
// by bisection: 2.76 N s alone, 5.79 N s at T 0.55, 6.65 N s at T 0.5).
TEST(PushExperiment, SteppingRecoversTwiceWhatBalancingAloneFallsAt) {
  const PushExperiment e = paper();
  auto setup = std::make_unique<PushRunner>(e);
  ASSERT_TRUE(setup->run_setup(nullptr, nullptr));
  const PushBounds b = setup->bounds(e.pushes[0].direction_xy);
  const double j0 = b.j0_Ns;
  EXPECT_NEAR(b.r_max_m, 0.02, 1e-9);
  auto trial = [&](double j0_fraction, bool stepping, double step_time_s) {
    auto run = std::make_unique<PushRunner>(*setup);
    run->set_stepping(stepping, e.placement_model, step_time_s);
    const PushResult r =
        run->run_push(j0_fraction * j0, e.pushes[0].direction_xy, nullptr, nullptr);
    std::printf("%.2f J0, stepping %s (T %.2f s): %s; %s\n", j0_fraction, stepping ? "on" : "off",
                step_time_s, r.recovered ? "recovered" : (r.fall.fallen ? "fell" : "not recovered"),
                sim::describe_standing(r.judged ? r.standing : r.standing_end).c_str());
    return r;
  };
  EXPECT_TRUE(trial(0.95, false, e.step_time_s).recovered);
  for (double f : {1.1, 2.2}) {
    auto run = std::make_unique<PushRunner>(*setup);
    run->set_stepping(false, e.placement_model, e.step_time_s);
    const PushResult off = run->run_push(f * j0, e.pushes[0].direction_xy, nullptr, nullptr);
    EXPECT_FALSE(off.recovered) << f;
    // Judged not standing; followed on, it falls (the joints' velocity limits slow the fall).
    run->run_on(off.simulated_s + 3.0, nullptr, nullptr);
    const PushResult& later = run->result();
    EXPECT_TRUE(later.fall.fallen || (later.faults & control::kFaultFall) != 0) << f;
  }
  for (double f : {1.1, 1.6, 2.0}) {
    const PushResult on = trial(f, true, e.step_time_s);
    EXPECT_TRUE(on.recovered) << f;
    EXPECT_TRUE(on.touched_down) << f;
  }
  const PushResult twice = trial(2.2, true, 0.5);
  EXPECT_TRUE(twice.touched_down);
  EXPECT_TRUE(twice.recovered);
}

// A forward push the ICP trigger sees too late (balancing turns it into trunk pitch): with the
// angular momentum in the trigger (StepConfig::trigger_angular_momentum_gain, 1 by default) the
// step comes 0.1 s after the push and recovers; with the ICP alone (0) it does not.
TEST(PushExperiment, AngularMomentumInTheTriggerStepsForward) {
  PushExperiment e = paper();
  e.pushes[0].direction_xy = {1.0, 0.0};
  e.pushes[0].j0_fraction = 0.0;
  e.pushes[0].impulse_Ns = 11.0;  // beyond balancing alone's 10.5 N s forward
  e.trigger_angular_momentum_gain = 0.0;
  const PushResult icp_only = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, icp_only).c_str());
  EXPECT_FALSE(icp_only.recovered);
  if (icp_only.triggered) {
    EXPECT_GT(icp_only.trigger_s - icp_only.push_start_s, 0.3);  // late
  }
  e.trigger_angular_momentum_gain = control::StepConfig{}.trigger_angular_momentum_gain;
  ASSERT_EQ(e.trigger_angular_momentum_gain, 1.0);
  const PushResult with_l = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, with_l).c_str());
  EXPECT_TRUE(with_l.triggered);
  EXPECT_LT(with_l.trigger_s - with_l.push_start_s, 0.15);
  EXPECT_TRUE(with_l.touched_down);
  EXPECT_TRUE(with_l.recovered);
}

// The forward target (docs/design.md, targets: >= 80% of J1) at T 0.4 s: 0.75 J1 forward
// recovers (standing 3 s after the touchdown); 0.8 J1 is captured by the step (no fall, no stop)
// but comes to rest only about 3.1 s after the touchdown, 0.1 s past the judgement
// (docs/results.md); balancing alone falls.
TEST(PushExperiment, ForwardStepRecoversThreeQuartersOfJ1AndCapturesEightyPercent) {
  PushExperiment e = paper();
  e.pushes[0].direction_xy = {1.0, 0.0};
  e.pushes[0].j0_fraction = 0.0;
  e.step_time_s = 0.4;
  PushRunner probe(e);
  const double j1 = probe.bounds(e.pushes[0].direction_xy).j1_Ns;
  EXPECT_NEAR(j1, 15.56, 0.01);
  e.pushes[0].impulse_Ns = 0.75 * j1;
  const PushResult three_quarters = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, three_quarters).c_str());
  EXPECT_TRUE(three_quarters.triggered);
  EXPECT_TRUE(three_quarters.recovered);
  e.pushes[0].impulse_Ns = 0.8 * j1;
  e.settle_s = 4.0;
  const PushResult eighty = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, eighty).c_str());
  EXPECT_TRUE(eighty.triggered);
  EXPECT_TRUE(eighty.recovered) << "standing 4 s after the touchdown";
  e.settle_s = 3.0;
  e.stepping = false;
  const PushResult alone = run_push_experiment(e, nullptr, nullptr);
  EXPECT_FALSE(alone.recovered);
}

// The run lasts until its judgement, 3 s after the touchdown, and is judged then: the judgement
// is the standing monitor's at that tick.
TEST(PushExperiment, TheRunIsJudgedAtTheTimeItSays) {
  const PushExperiment e = paper();
  EXPECT_DOUBLE_EQ(e.settle_s, 3.0);
  EXPECT_DOUBLE_EQ(PushExperiment{}.settle_s, kMinSettle_s);
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  ASSERT_TRUE(r.judged);
  EXPECT_NEAR(r.judged_at_s, r.last_touchdown_s + e.settle_s, 1e-6);
  EXPECT_NEAR(r.simulated_s, r.judged_at_s, 1e-9) << "the run ends at its judgement";
  EXPECT_DOUBLE_EQ(r.standing.time_s, r.judged_at_s);
  EXPECT_GE(r.standing.standing_since_s, r.last_touchdown_s + 1.0) << "a second of slow CoM";
  EXPECT_TRUE(r.recovered);
}

// A second push on two feet 2.5 s after the touchdown: after the old judgement (2 s) and before
// the new one (3 s). The robot is no longer standing at the judgement: not recovered.
TEST(PushExperiment, AFallOrAStumbleAfterTheOldJudgementIsSeen) {
  const PushExperiment e = paper();
  auto setup = std::make_unique<PushRunner>(e);
  ASSERT_TRUE(setup->run_setup(nullptr, nullptr));
  const double impulse = setup->default_impulse_Ns();
  auto first = std::make_unique<PushRunner>(*setup);
  const PushResult clean = first->run_push(impulse, e.pushes[0].direction_xy, nullptr, nullptr);
  ASSERT_TRUE(clean.recovered);
  auto late = std::make_unique<PushRunner>(*setup);
  sim::Push second;
  second.body = -1;
  second.direction_W = model::Vec3(0.0, 1.0, 0.0);
  second.duration_s = 0.1;
  second.force_N = 300.0;  // 30 N s toward the left
  second.start_s = clean.touchdown_s + 2.5;
  ASSERT_TRUE(late->loop().sim().add_push(second));
  const PushResult r = late->run_push(impulse, e.pushes[0].direction_xy, nullptr, nullptr);
  std::printf("%s", format_push_result(e, r).c_str());
  EXPECT_NEAR(r.touchdown_s, clean.touchdown_s, 1e-9) << "the same run up to the second push";
  EXPECT_FALSE(r.recovered);
  EXPECT_TRUE(r.fall.fallen || (r.judged && !r.standing.standing));
  EXPECT_NE(r.recovery_failures & (kRecoveryFell | kRecoveryNotStanding), 0u);
  if (r.fall.fallen) {
    EXPECT_GT(r.fall_time_s, clean.touchdown_s + 2.0);
  }
}

// Recovered() itself: each condition; a fall between the old 2 s and the 3 s judgement counts.
TEST(Recovery, EachConditionAndTheJudgementTime) {
  RecoveryEvidence e;
  e.push_applied = true;
  e.push_end_s = 5.0;
  e.last_touchdown_s = 6.0;
  e.judged_at_s = 9.0;
  e.standing = true;
  EXPECT_DOUBLE_EQ(recovery_judgement_s(e, 3.0), 9.0);
  EXPECT_TRUE(recovered(e, 3.0));
  auto failures = [](RecoveryEvidence x) { return recovery_failures(x, 3.0); };
  RecoveryEvidence x = e;
  x.fall_s = 8.5;  // after touchdown + 2 s
  EXPECT_EQ(failures(x), kRecoveryFell);
  x = e;
  x.safe_stop_s = 7.0;
  EXPECT_EQ(failures(x), kRecoverySafeStop);
  x = e;
  x.diverged_s = 7.0;
  EXPECT_EQ(failures(x), kRecoveryDiverged);
  x = e;
  x.standing = false;
  EXPECT_EQ(failures(x), kRecoveryNotStanding);
  x = e;
  x.judged_at_s = 8.0;  // the old 2 s: too early
  EXPECT_EQ(failures(x), kRecoveryNotJudged);
  x = e;
  x.push_applied = false;
  EXPECT_EQ(failures(x), kRecoveryNoPush | kRecoveryNotJudged);
  x = e;
  x.step_under_way = true;
  EXPECT_LT(recovery_judgement_s(x, 3.0), 0.0);
  x = e;
  x.last_touchdown_s = -1.0;  // no step: from the push's end
  EXPECT_DOUBLE_EQ(recovery_judgement_s(x, 3.0), 8.0);
  EXPECT_EQ(recovery_failure_names(kRecoveryFell | kRecoveryNotStanding), "fell, not standing");
}

TEST(PushExperiment, NoHeapAllocationOverAWholeRecoveryRun) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  const PushExperiment e = paper();
  auto runner = std::make_unique<PushRunner>(e);
  const double impulse = runner->default_impulse_Ns();
  PushResult r;
  std::size_t allocations = 0;
  bool set_up = false;
  {
    const testing::AllocationGuard guard;
    set_up = runner->run_setup(nullptr, nullptr);
    r = runner->run_push(impulse, e.pushes[0].direction_xy, nullptr, nullptr);
    allocations = guard.count();
  }
  EXPECT_TRUE(set_up);
  EXPECT_TRUE(r.recovered);
  EXPECT_GT(r.simulated_s, 7.0);
  EXPECT_EQ(allocations, 0u);
}

TEST(PushExperiment, FileErrorsNameTheField) {
  auto message_of = [](const std::string& text) {
    try {
      parse_push_experiment(text, "e.yaml");
    } catch (const std::runtime_error& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  EXPECT_NE(message_of("experiment:\n  placement_model: zmp\n")
                .find("e.yaml:2:20: experiment.placement_model: found 'zmp', expected flip or lip"),
            std::string::npos);
  EXPECT_NE(
      message_of("experiment:\n  push: {direction: [0, 0]}\n").find("experiment.push.direction"),
      std::string::npos);
  EXPECT_NE(message_of("experiment:\n  stance: middle\n")
                .find("e.yaml:2:11: experiment.stance: found 'middle', expected left, right or "
                      "two_feet"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  push: {link: nose}\n").find("experiment.push.link"),
            std::string::npos);
  // A name is a name, also when it holds YAML.
  EXPECT_EQ(message_of("experiment:\n  push: {link: 'root_link, link: l_foot'}\n")
                .rfind("e.yaml:2:16: experiment.push.link: found 'root_link, link: l_foot', "
                       "expected a body",
                       0),
            0u);
  EXPECT_NE(
      message_of("experiment:\n  push: {j0_fraction: 1, impulse_Ns: 2}\n").find("one of them"),
      std::string::npos);
  EXPECT_EQ(message_of("experiment:\n  push: {impulse_Ns: 1e308}\n"),
            "e.yaml:2:22: experiment.push.impulse_Ns: found '1e308', expected a number in [0, "
            "1000] N s");
  EXPECT_EQ(message_of("experiment:\n  push: {impulse_Ns: 1000, duration_s: 1e-320}\n"),
            "e.yaml:2:22: experiment.push.impulse_Ns: found '1000', expected an impulse whose "
            "force over duration_s is finite");
  EXPECT_NE(message_of("experiment:\n  steping: true\n").find("unknown key 'steping'"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  rate_hz: 500\n").find("1000 or 100"), std::string::npos);
  EXPECT_NE(message_of("experiment:\n  gain_ramp_s: -1\n").find("experiment.gain_ramp_s"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  gain_ramp_s: .inf\n").find("experiment.gain_ramp_s"),
            std::string::npos);
  EXPECT_EQ(message_of("experiment:\n  settle_s: 2\n"),
            "e.yaml:2:13: experiment.settle_s: found '2', expected a number in [3, 600] s "
            "(recovered means standing at least 3 s after the last touchdown, "
            "hil/experiments/recovery.hpp)");
  EXPECT_EQ(message_of(""),
            "e.yaml: (top level): found nothing (an empty or comment-only file), expected a map "
            "of sections");
  // Scenario sections an experiment would not use are refused, not ignored.
  for (const char* section : {"pushes", "duration_s", "initial", "posture_hold"}) {
    EXPECT_EQ(message_of(std::string(section) + ": 1\n"),
              "e.yaml:1:" + std::to_string(std::string(section).size() + 3) + ": " + section +
                  ": found a scenario section an experiment does not use, expected " +
                  (std::string(section) == "pushes"
                       ? "the experiment's pushes, experiment.push or experiment.pushes"
                   : std::string(section) == "duration_s"
                       ? "the experiment's length, experiment.max_duration_s"
                   : std::string(section) == "initial"
                       ? "no initial section (the experiment starts standing, settled)"
                       : "no posture_hold (the experiment's controller holds the robot)"));
  }
  // A push that cannot be applied whole.
  EXPECT_EQ(message_of("experiment:\n  push: {duration_s: 0.0001}\n"),
            "e.yaml:2:22: experiment.push.duration_s: found 0.0001 s, expected at least one "
            "physics sub-step, sim.period_s / sim.substeps = 0.00025 s");
  EXPECT_EQ(message_of("experiment:\n  one_foot_at_s: 2\n  max_duration_s: 3\n"),
            "e.yaml:3:19: experiment.max_duration_s: found 3 s, expected a run long enough for the "
            "push to end, > 3.45 s (one_foot_at_s or gain_ramp_s, + push.after_one_foot_s + "
            "push.duration_s)");
  // The gain ramp reaches the controller's configuration; off by default.
  EXPECT_EQ(experiment_controller_config(
                parse_push_experiment("experiment:\n  stepping: true\n", "e.yaml"))
                .gain_ramp_s,
            0.0);
  EXPECT_EQ(experiment_controller_config(
                parse_push_experiment("experiment:\n  gain_ramp_s: 0.75\n", "e.yaml"))
                .gain_ramp_s,
            0.75);
}

// The dump (`push-recovery --print-config`): every experiment key with its effective value, the
// controller's fields as the experiment sets them, the plant's sections.
TEST(PushExperiment, TheDumpShowsTheEffectiveValues) {
  const PushExperiment e = parse_push_experiment(
      "experiment:\n  step_time_s: 0.45\n  push: {impulse_Ns: 5.5, duration_s: 0.05}\n"
      "  rate_hz: 100\nsim: {substeps: 6}\n",
      "e.yaml");
  const std::string dump = experiment_yaml(e);
  for (const char* part :
       {"\n  step_time_s: 0.45\n", "\n    impulse_Ns: 5.5\n", "\n    duration_s: 0.05\n",
        "\n  rate_hz: 100\n", "\n  period_s: 0.01  #", "\n      step_time_s: 0.45  #", "\nsim:\n",
        "\n  substeps: 6\n", "\nsensors:\n", "\nmismatch:\n", "\nfall:\n"}) {
    EXPECT_NE(dump.find(part), std::string::npos) << part << " not in\n" << dump;
  }
  EXPECT_EQ(dump.find("j0_fraction"), std::string::npos) << "the impulse is given in N s";
}

// The experiment's CSV: the header from PushCsvRecord's column list, the names and order the plot
// tools read (hil/plots/), and a row with as many values.
TEST(PushExperiment, TheCsvColumnsAreTheRecordsOwnList) {
  const std::string expected =
      "time_s,phase,faults,com_x_m,com_y_m,com_z_m,com_ref_x_m,com_ref_y_m,com_ref_z_m,icp_x_m,"
      "icp_y_m,icp_est_x_m,icp_est_y_m,cop_est_x_m,cop_est_y_m,cp_pred_x_m,cp_pred_y_m,target_x_m,"
      "target_y_m,l_sole_x_m,l_sole_y_m,r_sole_x_m,r_sole_y_m,r_sole_z_m,swing_ref_x_m,"
      "swing_ref_y_m,swing_ref_z_m,l_foot_x_min_m,l_foot_x_max_m,l_foot_y_min_m,l_foot_y_max_m,"
      "r_foot_x_min_m,r_foot_x_max_m,r_foot_y_min_m,r_foot_y_max_m,l_fz_N,r_fz_N,push_fx_N,"
      "push_fy_N,max_abs_tau_Nm,stance,step_index,l_sole_z_m";
  EXPECT_EQ(csv_header<PushCsvRecord>(), expected);
  PushCsvRecord r;
  r.time_s = 0.5;
  r.r_sole = model::Vec3(1.0, 2.0, 3.0);
  r.r_foot = {4.0, 5.0, 6.0, 7.0};
  r.max_abs_tau_Nm = 8.0;
  r.stance = 1.0;
  r.step_index = 2.0;
  r.l_sole_z = 9.0;
  CsvRow row(10);
  visit_columns(row, r);
  EXPECT_EQ(
      row.text(),
      "0.5,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,1,2,3,0,0,0,0,0,0,0,4,5,6,7,0,0,0,0,8,1,2,9");
}

// The controller: section (the robot configuration file's reader): any controller field, the
// experiment's own keys mirrored from it, one or the other, the period the experiment's rate's.
TEST(PushExperiment, TheControllerSectionSetsAnyControllerField) {
  const PushExperiment e = parse_push_experiment(
      "experiment:\n  rate_hz: 100\ncontroller:\n  momentum:\n    com_kp_1ps2: 40\n"
      "  step:\n    model: lip\n    swing:\n      step_time_s: 0.6\n    limits:\n"
      "      max_forward_m: 0.15\n",
      "e.yaml");
  const control::ControllerConfig c = experiment_controller_config(e);
  EXPECT_EQ(c.momentum.com_kp_1ps2, 40.0);
  EXPECT_EQ(c.step.limits.max_forward_m, 0.15);
  EXPECT_EQ(c.step.model, control::PlacementModel::kLip);
  EXPECT_EQ(e.placement_model, control::PlacementModel::kLip);  // mirrored for the summary
  EXPECT_EQ(c.step.swing.step_time_s, 0.6);
  EXPECT_EQ(e.step_time_s, 0.6);
  EXPECT_EQ(c.period_s, 0.01);  // the rate's profile
  EXPECT_EQ(c.estimator.period_s, 0.01);
  EXPECT_EQ(c.momentum.com_kd_1ps, control::ControllerConfig{}.momentum.com_kd_1ps);
  // The experiment's own key still sets its field.
  EXPECT_FALSE(experiment_controller_config(
                   parse_push_experiment("experiment:\n  stepping: false\n", "e.yaml"))
                   .step.enabled);

  auto message_of = [](const std::string& text) {
    try {
      parse_push_experiment(text, "e.yaml");
    } catch (const std::runtime_error& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  EXPECT_EQ(message_of("experiment:\n  stepping: false\ncontroller:\n  step:\n    enabled: true\n"),
            "e.yaml:5: controller.step.enabled: expected either this or experiment.stepping, "
            "got both");
  EXPECT_EQ(message_of("controller:\n  period_s: 0.01\n"),
            "e.yaml:2: controller.period_s: expected 0.001 s (experiment.rate_hz 1000), got "
            "'0.01'");
  EXPECT_EQ(message_of("controller:\n  momentum:\n    com_kp_1ps2: -1\n"),
            "e.yaml:3: controller.momentum.com_kp_1ps2: expected a finite number >= 0, got '-1'");
  EXPECT_EQ(message_of("controller:\n  sequence:\n    com_target_y_m: 0.03\n"),
            "e.yaml:3: controller.sequence.com_target_y_m: expected inside "
            "controller.contact.cop_rectangle's y_min, y_max (m)");
  EXPECT_EQ(message_of("controller:\n  stepping: true\n").substr(0, 43),
            "e.yaml:2: controller.stepping: expected one");
}

TEST(PushRecoveryCommand, WritesTheSummaryAndNamesBadFiles) {
  PushRecoveryOptions o;
  o.experiment_path = "/nonexistent/experiment.yaml";
  o.progress = false;
  std::ostringstream out, err;
  EXPECT_EQ(push_recovery_command(o, out, err), 2);
  EXPECT_NE(err.str().find("/nonexistent/experiment.yaml: cannot open the experiment file"),
            std::string::npos);
  o.experiment_path.clear();
  o.placement_model = "zmp";
  err.str("");
  EXPECT_EQ(push_recovery_command(o, out, err), 2);
  EXPECT_NE(err.str().find("--model"), std::string::npos);
}

}  // namespace
}  // namespace icub::hil
