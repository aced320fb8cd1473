// Leg inverse kinematics of the stepping references: the leg chain against the model's FK,
// random reachable targets (from a 0.1-0.3 rad offset and from the home posture), the branch
// nearest the start, joint limits, targets out of reach, invalid inputs, both legs at once, the
// base for a CoM, no heap.
#include "control/leg_ik.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

using model::Foot;
using model::JointVector;
using model::Mat3;
using model::Se3;
using model::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMargin_rad = 0.1;  // random joints stay this far inside their limits
constexpr Foot kFeet[2] = {Foot::kLeft, Foot::kRight};

const model::Model& icub() { return model::icub_model(); }

// The model's own FK (whole tree) at root_link pose X_WRoot and joints q.
struct Fk {
  model::Data data;
  void run(const Se3& X_WRoot, const JointVector& q) {
    const int root = model::index(model::Frame::kRoot);
    const Se3 X_WB0 = X_WRoot * icub().X_AF[root].inverse();
    model::ConfigVector c = model::neutral_configuration();
    Eigen::Quaterniond quat(X_WB0.R);
    quat.normalize();
    c.head<3>() = X_WB0.p;
    c.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
    c.tail<model::kNumJoints>() = q;
    model::forward_kinematics(icub(), data, c);
    model::center_of_mass(icub(), data);
  }
  const Se3& sole(Foot foot) const { return model::frame_pose(data, model::sole_frame(foot)); }
};

double angle_between(const Mat3& A, const Mat3& B) {
  return Eigen::AngleAxisd(A * B.transpose()).angle();
}

Se3 random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond quat(u(rng), u(rng), u(rng), u(rng));
  quat.normalize();
  return {quat.toRotationMatrix(), Vec3(u(rng), u(rng), u(rng))};
}

// The root_link pose of the robot standing in posture q: left sole level (its axes = world's),
// the soles' midpoint at the world origin.
Se3 standing_root(const JointVector& q) {
  Fk fk;
  fk.run(Se3{}, q);
  Se3 X_WRoot;
  X_WRoot.R = fk.sole(Foot::kLeft).R.transpose();
  X_WRoot.p = -(X_WRoot.R * (0.5 * (fk.sole(Foot::kLeft).p + fk.sole(Foot::kRight).p)));
  return X_WRoot;
}

bool within_limits(const LegIk& ik, Foot foot, const LegJointVector& q) {
  for (int k = 0; k < kLegJoints; ++k) {
    const int j = ik.leg_joints(foot)[k];
    if (!(q[k] >= icub().q_lower_rad[j] && q[k] <= icub().q_upper_rad[j])) return false;
  }
  return true;
}

// Random leg joints uniform within the limits shrunk by kMargin_rad and, when range_rad is
// given, within range_rad of the home posture; the other joints at home.
JointVector random_leg_joints(const LegIk& ik, Foot foot, std::mt19937_64& rng,
                              double range_rad = kInf) {
  JointVector q = model::home_posture_rad();
  for (int j : ik.leg_joints(foot)) {
    q[j] = std::uniform_real_distribution<double>(
        std::max(icub().q_lower_rad[j] + kMargin_rad, q[j] - range_rad),
        std::min(icub().q_upper_rad[j] - kMargin_rad, q[j] + range_rad))(rng);
  }
  return q;
}

struct Stats {
  int n = 0, converged = 0, max_iterations = 0, iterations = 0;
  double max_position_m = 0.0, max_orientation_rad = 0.0;
  double max_fk_position_m = 0.0, max_fk_orientation_rad = 0.0;
  void print(const char* what) const {
    std::printf(
        "%s: %d/%d converged, iterations mean %.2f max %d; reported error max %.2e m %.2e rad, "
        "FK check max %.2e m %.2e rad\n",
        what, converged, n, static_cast<double>(iterations) / n, max_iterations, max_position_m,
        max_orientation_rad, max_fk_position_m, max_fk_orientation_rad);
  }
};

// Solves random targets for both legs from start(truth) and checks the result against the model's
// FK: errors < 0.1 mm and 0.1 deg, reported errors = the FK's, joints within the limits.
template <class Start>
Stats solve_random_targets(int per_leg, std::uint64_t seed, double range_rad, Start start) {
  const LegIk ik(icub());
  std::mt19937_64 rng(seed);
  Fk fk;
  Stats s;
  for (int n = 0; n < per_leg; ++n) {
    for (Foot foot : kFeet) {
      const Se3 X_WRoot = random_pose(rng);
      const JointVector q_true = random_leg_joints(ik, foot, rng, range_rad);
      fk.run(X_WRoot, q_true);
      const Se3 target = fk.sole(foot);
      LegJointVector q_leg = start(ik, foot, ik.leg_values(foot, q_true), rng);
      const LegIkResult r = ik.solve_leg(foot, X_WRoot, target, q_leg);

      JointVector q_sol = q_true;
      for (int k = 0; k < kLegJoints; ++k) q_sol[ik.leg_joints(foot)[k]] = q_leg[k];
      fk.run(X_WRoot, q_sol);
      const double e_p = (fk.sole(foot).p - target.p).norm();
      const double e_o = angle_between(target.R, fk.sole(foot).R);
      ++s.n;
      s.converged += r.converged();
      s.iterations += r.iterations;
      s.max_iterations = std::max(s.max_iterations, r.iterations);
      s.max_position_m = std::max(s.max_position_m, r.position_error_m);
      s.max_orientation_rad = std::max(s.max_orientation_rad, r.orientation_error_rad);
      s.max_fk_position_m = std::max(s.max_fk_position_m, e_p);
      s.max_fk_orientation_rad = std::max(s.max_fk_orientation_rad, e_o);
      EXPECT_EQ(r.status, LegIkStatus::kConverged) << "target " << n;
      EXPECT_LT(e_p, 1e-4) << "target " << n;
      EXPECT_LT(e_o, 0.1 * kDeg) << "target " << n;
      EXPECT_NEAR(e_p, r.position_error_m, 1e-9);
      EXPECT_NEAR(e_o, r.orientation_error_rad, 1e-7);
      EXPECT_TRUE(within_limits(ik, foot, q_leg)) << q_leg.transpose();
    }
  }
  return s;
}

TEST(LegIk, FindsTheLegChainsOfTheModel) {
  const LegIk ik(icub());
  ASSERT_TRUE(ik.valid());
  const char* names[2][kLegJoints] = {
      {"l_hip_pitch", "l_hip_roll", "l_hip_yaw", "l_knee", "l_ankle_pitch", "l_ankle_roll"},
      {"r_hip_pitch", "r_hip_roll", "r_hip_yaw", "r_knee", "r_ankle_pitch", "r_ankle_roll"}};
  for (int leg = 0; leg < 2; ++leg) {
    for (int k = 0; k < kLegJoints; ++k) {
      EXPECT_EQ(ik.leg_joints(kFeet[leg])[k], model::joint_index(names[leg][k]));
    }
  }
}

TEST(LegIk, LegChainMatchesTheModelsForwardKinematics) {
  const LegIk ik(icub());
  std::mt19937_64 rng(7);
  Fk fk;
  for (int n = 0; n < 200; ++n) {
    for (Foot foot : kFeet) {
      const Se3 X_WRoot = random_pose(rng);
      const JointVector q = random_leg_joints(ik, foot, rng);
      fk.run(X_WRoot, q);
      const Se3 X_RootSole = ik.sole_in_root(foot, ik.leg_values(foot, q));
      const Se3 expected = X_WRoot.inverse() * fk.sole(foot);
      EXPECT_LT((X_RootSole.p - expected.p).norm(), 1e-14);
      EXPECT_LT((X_RootSole.R - expected.R).cwiseAbs().maxCoeff(), 1e-14);
    }
  }
}

TEST(LegIk, ReachesRandomTargetsFromAnOffsetStart) {
  // Targets anywhere within the limits (less the margin); start: the true joints moved by
  // 0.1-0.3 rad each, either sign, clamped into the limits.
  const Stats s = solve_random_targets(
      1000, 20240601, kInf,
      [](const LegIk& ik, Foot foot, const LegJointVector& q, std::mt19937_64& rng) {
        LegJointVector q0 = q;
        for (int k = 0; k < kLegJoints; ++k) {
          const double d = std::uniform_real_distribution<double>(0.1, 0.3)(rng);
          const int j = ik.leg_joints(foot)[k];
          q0[k] = std::clamp(q[k] + ((rng() & 1) ? d : -d), icub().q_lower_rad[j],
                             icub().q_upper_rad[j]);
        }
        return q0;
      });
  s.print("offset start");
  EXPECT_EQ(s.converged, s.n);
}

TEST(LegIk, ReachesRandomTargetsFromTheHomePosture) {
  // Targets with every leg joint within 1 rad of home (and the limits less the margin): the
  // stepping workspace and much more. Across the whole joint box some targets lie in another
  // basin seen from home (the hip roll near 90 deg aligns hip pitch and yaw): about 3% there.
  const Stats s = solve_random_targets(
      1000, 99, 1.0, [](const LegIk& ik, Foot foot, const LegJointVector&, std::mt19937_64&) {
        return ik.leg_values(foot, model::home_posture_rad());
      });
  s.print("home start");
  EXPECT_EQ(s.converged, s.n);
}

TEST(LegIk, ReturnsTheBranchNearestTheStart) {
  // From 0.02 rad away the solver comes back to the joints that made the target (tight
  // tolerances so that the joints are determined to 1e-7 rad), and from the solution itself it
  // takes no step.
  LegIkConfig config;
  config.position_tolerance_m = 1e-11;
  config.orientation_tolerance_rad = 1e-10;
  const LegIk ik(icub(), config);
  std::mt19937_64 rng(3);
  Fk fk;
  for (int n = 0; n < 300; ++n) {
    for (Foot foot : kFeet) {
      const Se3 X_WRoot = random_pose(rng);
      const JointVector q_true = random_leg_joints(ik, foot, rng);
      fk.run(X_WRoot, q_true);
      const LegJointVector q_leg_true = ik.leg_values(foot, q_true);
      LegJointVector q_leg = q_leg_true;
      for (int k = 0; k < kLegJoints; ++k) q_leg[k] += (rng() & 1) ? 0.02 : -0.02;
      const LegIkResult r = ik.solve_leg(foot, X_WRoot, fk.sole(foot), q_leg);
      EXPECT_TRUE(r.converged());
      EXPECT_LT((q_leg - q_leg_true).cwiseAbs().maxCoeff(), 1e-7);
      const LegIkResult again = ik.solve_leg(foot, X_WRoot, fk.sole(foot), q_leg);
      EXPECT_TRUE(again.converged());
      EXPECT_EQ(again.iterations, 0);
    }
  }
}

TEST(LegIk, StopsAtAJointLimitAndReportsIt) {
  // The ankle roll 0.25 rad beyond its limit, everything else at home: no posture within the
  // limits reaches that sole pose.
  const LegIk ik(icub());
  const JointVector home = model::home_posture_rad();
  const Se3 X_WRoot = standing_root(home);
  Fk fk;
  for (Foot foot : kFeet) {
    for (double side : {-1.0, 1.0}) {
      const int ankle_roll = ik.leg_joints(foot)[5];
      JointVector q = home;
      q[ankle_roll] =
          side > 0 ? icub().q_upper_rad[ankle_roll] + 0.25 : icub().q_lower_rad[ankle_roll] - 0.25;
      fk.run(X_WRoot, q);
      LegJointVector q_leg = ik.leg_values(foot, home);
      const LegIkResult r = ik.solve_leg(foot, X_WRoot, fk.sole(foot), q_leg);
      EXPECT_EQ(r.status, LegIkStatus::kUnreachable);
      EXPECT_TRUE(r.limited_joints & (1u << 5)) << r.limited_joints;
      EXPECT_TRUE(within_limits(ik, foot, q_leg)) << q_leg.transpose();
      EXPECT_TRUE(q_leg.allFinite());
      EXPECT_EQ(q_leg[5],
                side > 0 ? icub().q_upper_rad[ankle_roll] : icub().q_lower_rad[ankle_roll]);
      EXPECT_LT(r.iterations, ik.config().max_iterations);  // stopped on the stall, not the cap
      EXPECT_GT(r.position_error_m + r.orientation_error_rad, 1e-3);
      std::printf("limited (%s, %+g): %d iterations, error %.1f mm %.2f deg, limited joints 0x%x\n",
                  foot == Foot::kLeft ? "left" : "right", side, r.iterations,
                  1e3 * r.position_error_m, r.orientation_error_rad / kDeg, r.limited_joints);
    }
  }
}

TEST(LegIk, TargetOutOfReachGivesFiniteJointsWithinLimits) {
  const LegIk ik(icub());
  const JointVector home = model::home_posture_rad();
  const Se3 X_WRoot = standing_root(home);
  Fk fk;
  fk.run(X_WRoot, home);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Foot foot : kFeet) {
    for (int n = 0; n < 50; ++n) {
      // 0.5-2 m away from where the sole stands (the leg is about 0.5 m long).
      const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
      Se3 target = fk.sole(foot);
      target.p += std::uniform_real_distribution<double>(0.5, 2.0)(rng) * d;
      LegJointVector q_leg = ik.leg_values(foot, home);
      const LegIkResult r = ik.solve_leg(foot, X_WRoot, target, q_leg);
      EXPECT_NE(r.status, LegIkStatus::kConverged);
      EXPECT_NE(r.status, LegIkStatus::kInvalidInput);
      EXPECT_TRUE(q_leg.allFinite());
      EXPECT_TRUE(within_limits(ik, foot, q_leg)) << q_leg.transpose();
      EXPECT_TRUE(std::isfinite(r.position_error_m) && std::isfinite(r.orientation_error_rad));
      EXPECT_GT(r.position_error_m, 0.05);
    }
    // Straight down, 0.2 m too low: the leg straightens (the knee near 0, the singularity) and
    // the sole stops 0.2 m minus the home posture's knee slack short of the target.
    Se3 target = fk.sole(foot);
    target.p.z() -= 0.2;
    LegJointVector q_leg = ik.leg_values(foot, home);
    const LegIkResult r = ik.solve_leg(foot, X_WRoot, target, q_leg);
    EXPECT_EQ(r.status, LegIkStatus::kUnreachable);
    EXPECT_TRUE(within_limits(ik, foot, q_leg));
    EXPECT_LT(std::abs(q_leg[3]), 0.05) << q_leg.transpose();
    EXPECT_GT(r.position_error_m, 0.18);
    EXPECT_LT(r.position_error_m, 0.2);
    std::printf("0.2 m too low: %d iterations, error %.1f mm %.2f deg, knee %.3f rad\n",
                r.iterations, 1e3 * r.position_error_m, r.orientation_error_rad / kDeg, q_leg[3]);
  }
}

TEST(LegIk, InvalidInputsAreReportedAndWriteNothing) {
  const LegIk ik(icub());
  const JointVector home = model::home_posture_rad();
  const Se3 X_WRoot = standing_root(home);
  Fk fk;
  fk.run(X_WRoot, home);
  const Se3 sole = fk.sole(Foot::kLeft);
  const LegJointVector q0 = ik.leg_values(Foot::kLeft, home);
  auto expect_invalid = [&](const Se3& root, const Se3& target, const LegJointVector& start) {
    LegJointVector q = start;
    const LegIkResult r = ik.solve_leg(Foot::kLeft, root, target, q);
    EXPECT_EQ(r.status, LegIkStatus::kInvalidInput);
    EXPECT_FALSE(r.converged());
    for (int k = 0; k < kLegJoints; ++k) {
      EXPECT_TRUE(q[k] == start[k] || (std::isnan(q[k]) && std::isnan(start[k])));
    }
  };
  for (double bad : {kNaN, kInf, -kInf}) {
    Se3 X = sole;
    X.p.y() = bad;
    expect_invalid(X_WRoot, X, q0);
    X = sole;
    X.R(1, 2) = bad;
    expect_invalid(X_WRoot, X, q0);
    X = X_WRoot;
    X.p.x() = bad;
    expect_invalid(X, sole, q0);
    X = X_WRoot;
    X.R(0, 0) = bad;
    expect_invalid(X, sole, q0);
    LegJointVector q = q0;
    q[3] = bad;
    expect_invalid(X_WRoot, sole, q);
  }
  Se3 skewed = sole;  // not a rotation
  skewed.R(0, 1) += 0.01;
  expect_invalid(X_WRoot, skewed, q0);
  Se3 mirrored = sole;  // orthonormal but improper
  mirrored.R.col(2) *= -1.0;
  expect_invalid(X_WRoot, mirrored, q0);

  // Both legs: a bad q_current or base writes nothing; a bad sole only that leg's status.
  JointVector q_ref = JointVector::Constant(7.0);
  JointVector q_bad = home;
  q_bad[0] = kNaN;
  LegsIkResult both = ik.solve_legs(X_WRoot, sole, fk.sole(Foot::kRight), q_bad, q_ref);
  EXPECT_EQ(both[Foot::kLeft].status, LegIkStatus::kInvalidInput);
  EXPECT_EQ(both[Foot::kRight].status, LegIkStatus::kInvalidInput);
  EXPECT_EQ(q_ref, JointVector::Constant(7.0));
  Se3 bad_sole = sole;
  bad_sole.p.x() = kNaN;
  both = ik.solve_legs(X_WRoot, bad_sole, fk.sole(Foot::kRight), home, q_ref);
  EXPECT_EQ(both[Foot::kLeft].status, LegIkStatus::kInvalidInput);
  EXPECT_EQ(both[Foot::kRight].status, LegIkStatus::kConverged);
  EXPECT_EQ(q_ref, home);  // the left leg keeps its joints, the right one is already there

  LegIk ik_com(icub());
  q_ref.setConstant(7.0);
  const BaseForComResult c = ik_com.solve_base_for_com(Vec3(kNaN, 0.0, 0.5), X_WRoot, sole,
                                                       fk.sole(Foot::kRight), home, q_ref);
  EXPECT_FALSE(c.valid);
  EXPECT_FALSE(c.converged);
  EXPECT_EQ(q_ref, JointVector::Constant(7.0));
}

TEST(LegIk, SolvesBothLegsAndLeavesTheOtherJoints) {
  const LegIk ik(icub());
  std::mt19937_64 rng(5);
  Fk fk;
  for (int n = 0; n < 200; ++n) {
    const Se3 X_WRoot = random_pose(rng);
    JointVector q_true = random_leg_joints(ik, Foot::kLeft, rng, 1.0);
    const JointVector q_right = random_leg_joints(ik, Foot::kRight, rng, 1.0);
    for (int j : ik.leg_joints(Foot::kRight)) q_true[j] = q_right[j];
    for (int j = 0; j < 11; ++j) q_true[j] = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
    fk.run(X_WRoot, q_true);
    const Se3 left = fk.sole(Foot::kLeft), right = fk.sole(Foot::kRight);
    // Start: the upper body as in the target, the legs at home; solve in place (q_ref aliases).
    JointVector q = model::home_posture_rad();
    q.head<11>() = q_true.head<11>();
    const JointVector before = q;
    const LegsIkResult r = ik.solve_legs(X_WRoot, left, right, q, q);
    EXPECT_TRUE(r.converged());
    EXPECT_EQ(q.head<11>(), before.head<11>());  // torso and arms untouched, bit for bit
    fk.run(X_WRoot, q);
    EXPECT_LT((fk.sole(Foot::kLeft).p - left.p).norm(), 1e-4);
    EXPECT_LT((fk.sole(Foot::kRight).p - right.p).norm(), 1e-4);
    EXPECT_LT(angle_between(fk.sole(Foot::kLeft).R, left.R), 0.1 * kDeg);
    EXPECT_LT(angle_between(fk.sole(Foot::kRight).R, right.R), 0.1 * kDeg);
  }
}

TEST(LegIk, FindsTheBaseForADesiredCom) {
  // Standing at home with the soles fixed. Reachable requests by construction: the CoM of the
  // posture with the base moved by up to 4 cm forward, backward and sideways and 1-5 cm down
  // (the knees are nearly straight at home: there is no room upward), its legs solved. With the
  // default gain and with the plain fixed point (gain 1).
  for (double gain : {LegIkConfig{}.com_gain, 1.0}) {
    LegIkConfig config;
    config.com_gain = gain;
    LegIk ik(icub(), config);
    const JointVector home = model::home_posture_rad();
    const Se3 X_WRoot0 = standing_root(home);
    Fk fk;
    fk.run(X_WRoot0, home);
    const Se3 left = fk.sole(Foot::kLeft), right = fk.sole(Foot::kRight);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int max_iterations = 0, total_iterations = 0;
    double max_residual = 0.0;
    constexpr int kRequests = 300;
    for (int n = 0; n < kRequests; ++n) {
      Se3 X_WRoot = X_WRoot0;
      X_WRoot.p += Vec3(0.04 * u(rng), 0.04 * u(rng), -0.03 + 0.02 * u(rng));
      JointVector q_ref;
      ASSERT_TRUE(ik.solve_legs(X_WRoot, left, right, home, q_ref).converged());
      fk.run(X_WRoot, q_ref);
      const Vec3 com_desired = fk.data.p_WCom;
      const BaseForComResult r =
          ik.solve_base_for_com(com_desired, X_WRoot0, left, right, home, q_ref);
      ASSERT_TRUE(r.valid);
      EXPECT_TRUE(r.converged) << n << ": residual " << r.com_residual_W.norm();
      EXPECT_TRUE(r.legs.converged());
      EXPECT_EQ(r.X_WRoot.R, X_WRoot0.R);
      EXPECT_EQ(q_ref.head<11>(), home.head<11>());
      // Independently: the model's CoM and soles for the returned base and joints.
      fk.run(r.X_WRoot, q_ref);
      EXPECT_LT((fk.data.p_WCom - com_desired).norm(), 1e-4);
      EXPECT_LT((fk.data.p_WCom - r.p_WCom).norm(), 1e-12);
      EXPECT_LT((fk.sole(Foot::kLeft).p - left.p).norm(), 1e-4);
      EXPECT_LT((fk.sole(Foot::kRight).p - right.p).norm(), 1e-4);
      max_iterations = std::max(max_iterations, r.iterations);
      total_iterations += r.iterations;
      max_residual = std::max(max_residual, r.com_residual_W.norm());
    }
    std::printf(
        "base for a CoM, gain %.1f: %d requests, iterations mean %.2f max %d, residual max %.2e "
        "m\n",
        gain, kRequests, static_cast<double>(total_iterations) / kRequests, max_iterations,
        max_residual);
    EXPECT_LT(max_iterations, ik.config().com_max_iterations);
  }
}

TEST(LegIk, ACoMOutOfReachEndsUnconvergedWithinLimits) {
  // 10 cm above the standing CoM: the straight legs cannot lift it.
  LegIk ik(icub());
  const JointVector home = model::home_posture_rad();
  const Se3 X_WRoot0 = standing_root(home);
  Fk fk;
  fk.run(X_WRoot0, home);
  JointVector q_ref;
  const BaseForComResult r =
      ik.solve_base_for_com(fk.data.p_WCom + Vec3(0.0, 0.0, 0.1), X_WRoot0, fk.sole(Foot::kLeft),
                            fk.sole(Foot::kRight), home, q_ref);
  // The base rises until the CoM is there, but the legs, straight, leave the soles behind: not
  // converged, the legs' errors say by how much.
  EXPECT_TRUE(r.valid);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(q_ref.allFinite() && r.X_WRoot.p.allFinite() && r.p_WCom.allFinite());
  for (Foot foot : kFeet) {
    EXPECT_TRUE(within_limits(ik, foot, ik.leg_values(foot, q_ref)));
    EXPECT_EQ(r.legs[foot].status, LegIkStatus::kUnreachable);
    EXPECT_GT(r.legs[foot].position_error_m, 0.05);
  }
}

TEST(LegIk, LeavesTheHyperextendedKneeForTheBentBranch) {
  // Started with the knee at its +4 deg stop (bent backwards), Newton alone would shorten the
  // leg against the stop; the solver must still find the bent-knee solution that made the target.
  // Knees bent by more than 0.12 rad in the targets: a target with less has a mirror solution
  // with the knee backwards within the stop, which is then the nearest and a right answer.
  const LegIk ik(icub());
  std::mt19937_64 rng(23);
  Fk fk;
  int solved = 0;
  for (int n = 0; n < 200; ++n) {
    for (Foot foot : kFeet) {
      const Se3 X_WRoot = random_pose(rng);
      JointVector q_true = random_leg_joints(ik, foot, rng, 1.0);
      const int knee = ik.leg_joints(foot)[3];
      q_true[knee] = std::min(q_true[knee], -0.12);
      fk.run(X_WRoot, q_true);
      LegJointVector q_leg = ik.leg_values(foot, q_true);
      q_leg[3] = icub().q_upper_rad[ik.leg_joints(foot)[3]];
      const LegIkResult r = ik.solve_leg(foot, X_WRoot, fk.sole(foot), q_leg);
      EXPECT_TRUE(r.converged()) << n;
      EXPECT_LT(q_leg[3], 0.0);
      solved += r.converged();
    }
  }
  EXPECT_EQ(solved, 400);
}

TEST(LegIk, DoesNotAllocate) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  LegIk ik(icub());
  const JointVector home = model::home_posture_rad();
  const Se3 X_WRoot0 = standing_root(home);
  Fk fk;
  fk.run(X_WRoot0, home);
  const Se3 left = fk.sole(Foot::kLeft), right0 = fk.sole(Foot::kRight);
  const Vec3 com0 = fk.data.p_WCom;
  JointVector q = home;
  double sink = 0.0;
  const testing::EigenMallocForbidden no_eigen_malloc;
  const testing::AllocationGuard guard;
  for (int k = 0; k < 2000; ++k) {
    // A sway and a step of the right foot, and now and then a target out of reach.
    const double s = std::sin(1e-2 * k);
    Se3 X_WRoot = X_WRoot0;
    X_WRoot.p += Vec3(0.0, 0.04 * s, -0.01);
    Se3 right = right0;
    right.p += Vec3(0.05 * s, 0.0, 0.03 * std::abs(s));
    if (k % 100 == 0) right.p.z() -= 1.0;
    const LegsIkResult r = ik.solve_legs(X_WRoot, left, right, q, q);
    sink += r[Foot::kRight].position_error_m;
    LegJointVector q_leg = ik.leg_values(Foot::kLeft, q);
    sink += ik.solve_leg(Foot::kLeft, X_WRoot, left, q_leg).orientation_error_rad;
    if (k % 10 == 0) {
      JointVector q_ref;
      sink +=
          ik.solve_base_for_com(com0 + Vec3(0.0, 0.03 * s, -0.01), X_WRoot0, left, right0, q, q_ref)
              .com_residual_W.norm();
    }
  }
  const std::size_t allocations = guard.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace icub::control
