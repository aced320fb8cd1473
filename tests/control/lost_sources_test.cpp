// What the controller does when a source is lost for good (docs/FAULTS.md), in closed loop with
// the simulator, from snapshots of the paper experiment's set-up (two feet, one foot): an arm
// joint lost holds that arm and keeps balancing; the IMU lost gives the base from the feet's
// kinematics; either ends stepping (a lifted foot is put down, a step under way finishes) and the
// robot stands on two feet. A leg joint lost is the safe stop, whose hold keeps the robot up.
// Each run ends with the robot judged standing: no fall, CoM slower than 5 mm/s over the last
// second. Label sim.
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/sil/sim_truth.hpp"
#include "hil/sil/virtual_boards.hpp"
#include "model/gravity_stiffness.hpp"
#include "sim/fall_detector.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

int joint(std::string_view name) {
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (model::kJointNames[j] == name) return j;
  }
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

struct Outcome {
  double step_s = -1.0, touchdown_s = -1.0, fall_s = -1.0, safe_stop_s = -1.0;
  double still_since_s = 0.0;  // the CoM slower than 5 mm/s since
  double end_s = 0.0;
  double worst_base_error_rad = 0.0;  // the estimate's base orientation against the truth
  std::uint32_t degraded_seen = 0, faults = 0;
  Phase final_phase = Phase::kStartup;
  int bad_torque_ticks = 0;
  // The right (swing) sole's xy when the run starts and at the first touchdown, world, m.
  Eigen::Vector2d swing_xy_start = Eigen::Vector2d::Zero(),
                  swing_xy_touchdown = Eigen::Vector2d::Zero();
  bool standing() const { return fall_s < 0.0 && end_s - still_since_s >= 1.0; }
};

using Tamper = std::function<void(double t, SensorState&)>;

class LostSources : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    experiment_ = std::make_unique<hil::PushExperiment>(hil::load_push_experiment(
        std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml"));
    // Two feet: the run's first second (the estimator ready, no one-foot request); one foot: the
    // set-up up to the push.
    two_feet_ = std::make_unique<hil::PushRunner>(*experiment_);
    while (two_feet_->loop().sim().state().time_s < 1.0) two_feet_->loop().step();
    one_foot_ = std::make_unique<hil::PushRunner>(*experiment_);
    one_foot_ok_ = one_foot_->run_setup(nullptr, nullptr);
  }
  void SetUp() override { ASSERT_TRUE(one_foot_ok_) << "the set-up to one-foot balance failed"; }

  // From `from`'s snapshot: the experiment's push when `push` (push_delay_s later), the tamper
  // every tick, for duration_s.
  static Outcome run(const hil::PushRunner& from, bool push, double duration_s,
                     const Tamper& tamper, const char* what, double push_delay_s = 0.0) {
    const hil::PushExperiment& e = *experiment_;
    auto loop = std::make_unique<hil::InProcessLoop>(from.loop());
    if (!tamper) loop->controller().request_safe_stop();
    auto truth = std::make_unique<hil::Truth>();
    const model::Model& model = model::icub_model();
    const double t0 = loop->sim().state().time_s;
    if (push) {
      const model::Vec3 d(e.pushes[0].direction_xy[0], e.pushes[0].direction_xy[1], 0.0);
      const sim::Push p{.body = e.pushes[0].body,
                        .p_BPoint = e.pushes[0].point_m,
                        .direction_W = d.normalized(),
                        .force_N = from.default_impulse_Ns() / e.pushes[0].duration_s,
                        .start_s = t0 + push_delay_s,
                        .duration_s = e.pushes[0].duration_s};
      EXPECT_TRUE(loop->sim().add_push(p));
    }
    Outcome o;
    o.still_since_s = t0;
    auto right_sole_xy = [&] {
      return model::frame_pose(truth->data, model::Frame::kRightSole).p.head<2>().eval();
    };
    hil::update_truth(loop->sim(), *truth);
    o.swing_xy_start = right_sole_xy();
    for (;;) {
      const double t = loop->sim().state().time_s;
      o.end_s = t;
      if (t >= t0 + duration_s || o.fall_s >= 0.0) break;
      hil::update_truth(loop->sim(), *truth);
      if (sim::detect_fall(loop->sim().model(), truth->data, e.scenario.fall).fallen) o.fall_s = t;
      if (truth->data.v_WCom.head<2>().norm() >= 0.005) o.still_since_s = t;
      const Command& cmd = loop->step([&](SensorState& s) {
        if (tamper) tamper(t - t0, s);
      });
      for (int j = 0; j < model::kNumJoints; ++j) {
        if (!std::isfinite(cmd.tau_Nm[j]) ||
            std::abs(cmd.tau_Nm[j]) > model.torque_limit_Nm[j] * (1.0 + 1e-12)) {
          ++o.bad_torque_ticks;
          break;
        }
      }
      const EstimatedState& est = loop->controller().estimate();
      const Eigen::Quaterniond q_est(est.q[6], est.q[3], est.q[4], est.q[5]);
      const model::ConfigVector& q_true = loop->sim().state().q;
      const Eigen::Quaterniond q_sim(q_true[6], q_true[3], q_true[4], q_true[5]);
      if (est.ready) {
        o.worst_base_error_rad = std::max(o.worst_base_error_rad, q_est.angularDistance(q_sim));
      }
      if (cmd.phase == Phase::kStep && o.step_s < 0.0) o.step_s = t - t0;
      if (cmd.phase == Phase::kTouchdown && o.touchdown_s < 0.0) {
        o.touchdown_s = t - t0;
        o.swing_xy_touchdown = right_sole_xy();
      }
      if (cmd.phase == Phase::kSafeStop && o.safe_stop_s < 0.0) o.safe_stop_s = t - t0;
      o.degraded_seen |= cmd.degraded;
      o.faults = cmd.faults;
      o.final_phase = cmd.phase;
    }
    std::printf(
        "[lost-sources] %s: step %.3f s, touchdown %.3f s, safe stop %.3f s, fall %.3f s, still "
        "for %.2f s at the end, degraded 0x%x, faults 0x%x, final %s, worst base error %.2f "
        "mrad\n",
        what, o.step_s, o.touchdown_s, o.safe_stop_s, o.fall_s, o.end_s - o.still_since_s,
        o.degraded_seen, o.faults, phase_name(o.final_phase), 1e3 * o.worst_base_error_rad);
    return o;
  }

  static Tamper joint_lost(int j, double from_s) {
    return [j, from_s](double t, SensorState& s) {
      if (t < from_s) return;
      s.joint_status[static_cast<std::size_t>(j)].valid = false;
      s.joint_status[static_cast<std::size_t>(j)].age_s = t - from_s;
    };
  }
  static Tamper imu_lost(double from_s) {
    return [from_s](double t, SensorState& s) {
      if (t < from_s) return;
      s.imu.status.valid = false;
      s.imu.status.age_s = t - from_s;
    };
  }

  static std::unique_ptr<hil::PushExperiment> experiment_;
  static std::unique_ptr<hil::PushRunner> two_feet_, one_foot_;
  static bool one_foot_ok_;
};
std::unique_ptr<hil::PushExperiment> LostSources::experiment_;
std::unique_ptr<hil::PushRunner> LostSources::two_feet_, LostSources::one_foot_;
bool LostSources::one_foot_ok_ = false;

constexpr std::uint32_t kArm = kDegradedArmHeld | kDegradedTwoFeetOnly;
constexpr std::uint32_t kImu = kDegradedImu | kDegradedTwoFeetOnly;

TEST_F(LostSources, AnArmJointLostOnTwoFeetHoldsTheArmAndTheRobotStands) {
  const Outcome o =
      run(*two_feet_, false, 30.0, joint_lost(joint("r_elbow"), 0.0), "r_elbow, two feet");
  EXPECT_TRUE(o.standing());
  EXPECT_LT(o.safe_stop_s, 0.0);
  EXPECT_EQ(o.degraded_seen, kArm);
  EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
  EXPECT_EQ(o.bad_torque_ticks, 0);
}

TEST_F(LostSources, AnArmJointLostOnOneFootPutsTheFootDownAndTheRobotStands) {
  const Outcome o =
      run(*one_foot_, false, 30.0, joint_lost(joint("r_elbow"), 0.0), "r_elbow, one foot");
  EXPECT_TRUE(o.standing());
  EXPECT_LT(o.safe_stop_s, 0.0);
  EXPECT_GE(o.step_s, 0.0) << "the lifted foot is put down";
  EXPECT_GT(o.touchdown_s, o.step_s);
  EXPECT_EQ(o.degraded_seen, kArm);
  EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
}

TEST_F(LostSources, TheImuLostOnTwoFeetGivesTheBaseFromTheFeet) {
  const Outcome o = run(*two_feet_, false, 10.0, imu_lost(0.0), "IMU, two feet");
  EXPECT_TRUE(o.standing());
  EXPECT_LT(o.safe_stop_s, 0.0);
  EXPECT_EQ(o.degraded_seen, kImu);
  EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
  EXPECT_LT(o.worst_base_error_rad, 0.005);
}

TEST_F(LostSources, TheImuLostOnOneFootPutsTheFootDown) {
  const Outcome o = run(*one_foot_, false, 10.0, imu_lost(0.0), "IMU, one foot");
  EXPECT_TRUE(o.standing());
  EXPECT_LT(o.safe_stop_s, 0.0);
  EXPECT_GE(o.touchdown_s, 0.0);
  EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
  EXPECT_LT(o.worst_base_error_rad, 0.05);
}

// With nothing to capture a lost source's put-down goes straight back down where the foot lifted
// off (SequenceConfig::put_down_s): the foot hovers above that spot on one foot.
TEST_F(LostSources, APutDownGoesStraightBackWhereTheFootLiftedOff) {
  const ControllerConfig& c = one_foot_->loop().controller().config();
  const double detection_s = (c.safety.max_invalid_input_ticks + 1) * c.period_s;
  const struct {
    const char* what;
    Tamper tamper;
  } cases[] = {{"IMU, put down", imu_lost(0.0)},
               {"r_elbow, put down", joint_lost(joint("r_elbow"), 0.0)}};
  for (const auto& k : cases) {
    SCOPED_TRACE(k.what);
    const Outcome o = run(*one_foot_, false, 6.0, k.tamper, k.what);
    EXPECT_TRUE(o.standing());
    EXPECT_LT(o.safe_stop_s, 0.0);
    ASSERT_GE(o.touchdown_s, 0.0);
    // Without the IMU the base's tilt error (12-20 mrad) puts the ground some millimetres off the
    // reference: after put_down_s it descends on, at late_descent_mps within 50 ms, and finds a
    // ground up to 5 mm lower within the bound. Either way well before the nominal step's end.
    const double late_s = 0.05 + 0.005 / c.step.swing.late_descent_mps;
    EXPECT_LE(o.touchdown_s, detection_s + c.sequence.put_down_s + late_s);
    EXPECT_LT(o.touchdown_s, detection_s + c.step.swing.step_time_s);
    const double moved_m = (o.swing_xy_touchdown - o.swing_xy_start).norm();
    std::printf("[lost-sources] %s: landed %.1f mm from where it hovered\n", k.what, 1e3 * moved_m);
    EXPECT_LT(moved_m, 0.005);
  }
}

// A source lost on one foot shortly before the paper's push (1.8 J0 toward the lifted foot), at
// onsets a few milliseconds apart (states that differ as runs do) and the push 0.3 to 0.6 s
// later: the foot is down before the push or steps for it, and the robot stands. Before the
// straight put-down the IMU's case stood or fell with 10 ms of onset.
TEST_F(LostSources, ASourceLostBeforeThePushStandsAtEveryOnset) {
  for (const bool imu : {true, false}) {
    for (const double onset_s : {0.0, 0.027}) {
      for (const double before_s : {0.6, 0.45, 0.3}) {
        char what[96];
        std::snprintf(what, sizeof what, "%s lost at +%.3f s, %.2f s before the push",
                      imu ? "IMU" : "r_elbow", onset_s, before_s);
        SCOPED_TRACE(what);
        const Outcome o = run(*one_foot_, true, 8.0,
                              imu ? imu_lost(onset_s) : joint_lost(joint("r_elbow"), onset_s), what,
                              onset_s + before_s);
        EXPECT_TRUE(o.standing());
        EXPECT_LT(o.safe_stop_s, 0.0);
        EXPECT_GE(o.touchdown_s, 0.0);
        EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
      }
    }
  }
}

TEST_F(LostSources, TheImuLostInTheSwingFinishesTheStep) {
  const Outcome o = run(*one_foot_, true, 8.0, imu_lost(0.25), "IMU, the push's swing");
  EXPECT_TRUE(o.standing());
  EXPECT_LT(o.safe_stop_s, 0.0);
  EXPECT_GE(o.step_s, 0.0);
  EXPECT_LT(o.step_s, 0.25) << "the step started before the IMU went";
  EXPECT_GT(o.touchdown_s, 0.25);
  EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
  EXPECT_EQ(o.bad_torque_ticks, 0);
}

TEST_F(LostSources, ARequestedSafeStopHoldsTheRobotUp) {
  for (const hil::PushRunner* from : {two_feet_.get(), one_foot_.get()}) {
    const Outcome o = run(*from, false, 10.0, nullptr,
                          from == two_feet_.get() ? "requested, two feet" : "requested, one foot");
    EXPECT_TRUE(o.standing());
    EXPECT_EQ(o.final_phase, Phase::kSafeStop);
  }
}

TEST_F(LostSources, ALegJointLostIsTheSafeStopAndItsHoldStands) {
  // The lost encoder's joint gets the hold's feed-forward alone; the closed chain of the two legs
  // holds a leg joint. A torso joint without its encoder is the upper body on a constant torque:
  // it tips (not holdable, as an unpowered torso).
  for (const char* name : {"l_knee", "r_hip_pitch", "l_ankle_roll"}) {
    const Outcome o = run(*two_feet_, false, 10.0, joint_lost(joint(name), 0.0),
                          (std::string(name) + ", two feet").c_str());
    SCOPED_TRACE(name);
    EXPECT_NEAR(o.safe_stop_s, 0.021, 1.5e-3);
    EXPECT_TRUE(o.standing());
    EXPECT_EQ(o.final_phase, Phase::kSafeStop);
    EXPECT_EQ(o.bad_torque_ticks, 0);
  }
}

// The tick allocates nothing on the paths a lost source takes: an arm joint and the IMU lost on
// one foot (the put-down step, the base from the feet, the halved damping), then a leg joint
// lost (the safe stop's entry, its feed-forward QP, the hold).
TEST_F(LostSources, NoHeapAllocationThroughTheLostSourcesAndTheHold) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  auto loop = std::make_unique<hil::InProcessLoop>(one_foot_->loop());
  const auto arm = static_cast<std::size_t>(joint("r_elbow"));
  const auto knee = static_cast<std::size_t>(joint("l_knee"));
  std::uint32_t degraded = 0;
  bool stopped = false;
  std::size_t allocations = 0;
  {
    const testing::AllocationGuard guard;
    for (int k = 0; k < 3000; ++k) {
      const Command& c = loop->step([&](SensorState& s) {
        s.joint_status[arm].valid = false;
        s.imu.status.valid = false;
        if (k >= 2000) s.joint_status[knee].valid = false;
      });
      degraded |= c.degraded;
      stopped = stopped || c.phase == Phase::kSafeStop;
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(degraded & (kArm | kImu), kArm | kImu);
  EXPECT_TRUE(stopped);
}

// The hold's stiffness against the gravity stiffness of the postures it may hold: the home
// posture on either foot and the one-foot posture of the set-up (each foot fixed in turn: the
// whole weight above it). K - G positive definite with its smallest eigenvalue at least 0.3 of
// G's largest.
TEST_F(LostSources, TheHoldsStiffnessExceedsGravitysWithMargin) {
  const Controller& c = one_foot_->loop().controller();
  const model::JointVector& kp = c.hold_stiffness();
  model::Data data;
  model::JointMatrix G;
  const model::ConfigVector postures[] = {two_feet_->loop().controller().estimate().q,
                                          c.estimate().q};
  for (const model::ConfigVector& q : postures) {
    for (const model::Frame fixed : {model::Frame::kLeftSole, model::Frame::kRightSole}) {
      model::gravity_stiffness(model::icub_model(), data, q, fixed, G);
      const double g_max =
          Eigen::SelfAdjointEigenSolver<model::JointMatrix>(G).eigenvalues().maxCoeff();
      const model::JointMatrix K_minus_G = model::JointMatrix(kp.asDiagonal()) - G;
      const double margin =
          Eigen::SelfAdjointEigenSolver<model::JointMatrix>(K_minus_G).eigenvalues().minCoeff();
      std::printf("[hold] fixed %s: gravity stiffness max %.1f N m/rad, K - G min %.1f (%.2f)\n",
                  fixed == model::Frame::kLeftSole ? "left" : "right", g_max, margin,
                  margin / g_max);
      EXPECT_GT(g_max, 100.0) << "an upright robot tips about its stance ankle";
      EXPECT_GE(margin, 0.3 * g_max);
      // The boards' own position hold (the host's stop, their watchdog): a uniform K.
      const model::JointMatrix boards =
          hil::kPositionKp_Nmprad * model::JointMatrix::Identity() - G;
      const double boards_margin =
          Eigen::SelfAdjointEigenSolver<model::JointMatrix>(boards).eigenvalues().minCoeff();
      std::printf("[hold] the boards' K - G min %.1f (%.2f)\n", boards_margin,
                  boards_margin / g_max);
      EXPECT_GE(boards_margin, 0.3 * g_max);
    }
  }
}

}  // namespace
}  // namespace icub::control
