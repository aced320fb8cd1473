// Foot placement (paper III-B): the target clamp for each constraint (step length, clearance,
// crossing, the leg's forward and backward reach) on rotated stance feet, the
// nearest-point property of the clamp, the LIP / FLIP targets, invalid inputs, no heap.
#include "control/foot_placement.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kOmega0 = 4.22;
constexpr double kExp2321 = 10.185855069912932;                  // e^{4.22 * 0.55}
constexpr double kExp1266 = 3.5466376009821214;                  // e^{4.22 * 0.3}
constexpr model::FootRectangle kRect{-0.05, 0.10, -0.02, 0.02};  // the control rectangle
using model::Foot;

void expect_near(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x(), b.x(), tol) << a.transpose() << " vs " << b.transpose();
  EXPECT_NEAR(a.y(), b.y(), tol) << a.transpose() << " vs " << b.transpose();
}

struct Flags {
  bool clamped, max_length, min_distance, crossing;
};

void expect_flags(const StepTarget& t, Flags f) {
  EXPECT_TRUE(t.valid);
  EXPECT_EQ(t.clamped, f.clamped);
  EXPECT_EQ(t.max_length_active, f.max_length);
  EXPECT_EQ(t.min_distance_active, f.min_distance);
  EXPECT_EQ(t.crossing_active, f.crossing);
}

// Stance poses the cases run on: straight, turned, turned the other way round.
const PlanarPose kStances[] = {{{0.0, 0.0}, 0.0}, {{0.1, 0.05}, 0.5}, {{-0.3, 0.2}, -2.4}};

// The annulus and the crossing line alone: the leg's forward / backward reach out of the way.
StepLimits radial() {
  StepLimits l;
  l.max_forward_m = 1.0;
  l.max_backward_m = 1.0;
  return l;
}

// Clamp a target given in the stance frame; checks the world result against the stance-frame one.
StepTarget clamp_in_stance(const Eigen::Vector2d& s, const PlanarPose& X, Foot stance,
                           const StepLimits& limits = radial()) {
  const StepTarget t = clamp_step_target(X.to_world(s), X, stance, limits);
  expect_near(t.p_W, X.to_world(t.p_stance));
  EXPECT_EQ(t.yaw_rad, X.yaw_rad);  // kept parallel
  return t;
}

TEST(ClampStepTarget, InsideIsUnchanged) {
  for (const PlanarPose& X : kStances) {
    StepTarget t = clamp_in_stance({0.05, -0.2}, X, Foot::kLeft);
    expect_flags(t, {false, false, false, false});
    expect_near(t.p_stance, {0.05, -0.2});
    t = clamp_in_stance({-0.1, 0.15}, X, Foot::kRight);
    expect_flags(t, {false, false, false, false});
    expect_near(t.p_stance, {-0.1, 0.15});
  }
}

TEST(ClampStepTarget, TooFar) {
  for (const PlanarPose& X : kStances) {
    // |(0.3, -0.4)| = 0.5: back along the ray to 0.3 m, (0.18, -0.24).
    StepTarget t = clamp_in_stance({0.3, -0.4}, X, Foot::kLeft);
    expect_flags(t, {true, true, false, false});
    expect_near(t.p_stance, {0.18, -0.24});
    // Right stance foot, mirrored.
    t = clamp_in_stance({-0.3, 0.4}, X, Foot::kRight);
    expect_flags(t, {true, true, false, false});
    expect_near(t.p_stance, {-0.18, 0.24});
  }
}

TEST(ClampStepTarget, TooClose) {
  for (const PlanarPose& X : kStances) {
    // 0.11 m straight beside: out to the 0.12 m clearance.
    StepTarget t = clamp_in_stance({0.0, -0.11}, X, Foot::kLeft);
    expect_flags(t, {true, false, true, false});
    expect_near(t.p_stance, {0.0, -0.12});
    // (0.05, -0.1), 0.1118 m: radially to 0.12 m, still on the swing side.
    t = clamp_in_stance({0.05, -0.1}, X, Foot::kLeft);
    expect_flags(t, {true, false, true, false});
    expect_near(t.p_stance, Eigen::Vector2d(0.05, -0.1) * (0.12 / std::hypot(0.05, 0.1)));
    // A minimum step length above the clearance is the one enforced.
    StepLimits longer = radial();
    longer.min_step_length_m = 0.15;
    t = clamp_in_stance({0.0, -0.13}, X, Foot::kLeft, longer);
    expect_flags(t, {true, false, true, false});
    expect_near(t.p_stance, {0.0, -0.15});
    // On the stance foot itself: straight beside it.
    t = clamp_in_stance({0.0, 0.0}, X, Foot::kLeft);
    expect_flags(t, {true, false, true, false});
    expect_near(t.p_stance, {0.0, -0.12});
    t = clamp_in_stance({0.0, 0.0}, X, Foot::kRight);
    expect_near(t.p_stance, {0.0, 0.12});
  }
}

TEST(ClampStepTarget, Crossing) {
  const double x_r_min = std::sqrt(0.12 * 0.12 - 0.1 * 0.1);  // 0.066332
  const double x_r_max = std::sqrt(0.3 * 0.3 - 0.1 * 0.1);    // 0.282843
  for (const PlanarPose& X : kStances) {
    // Left of a left stance foot: onto the line y = -0.1.
    StepTarget t = clamp_in_stance({0.1, 0.05}, X, Foot::kLeft);
    expect_flags(t, {true, false, false, true});
    expect_near(t.p_stance, {0.1, -0.1});
    // Crossing and too far: the corner of the line and the 0.3 m circle.
    t = clamp_in_stance({0.4, 0.2}, X, Foot::kLeft);
    expect_flags(t, {true, true, false, true});
    expect_near(t.p_stance, {x_r_max, -0.1});
    // Crossing and too close: the corner of the line and the 0.12 m circle.
    t = clamp_in_stance({0.02, 0.0}, X, Foot::kLeft);
    expect_flags(t, {true, false, true, true});
    expect_near(t.p_stance, {x_r_min, -0.1});
    t = clamp_in_stance({-0.02, 0.01}, X, Foot::kLeft);
    expect_near(t.p_stance, {-x_r_min, -0.1});
    // A right stance foot: the swing (left) foot stays at y >= 0.1.
    t = clamp_in_stance({0.1, -0.05}, X, Foot::kRight);
    expect_flags(t, {true, false, false, true});
    expect_near(t.p_stance, {0.1, 0.1});
    // Behind and slightly inside (y = -0.05): lifted to the line only.
    t = clamp_in_stance({-0.2, -0.05}, X, Foot::kLeft);
    expect_flags(t, {true, false, false, true});
    expect_near(t.p_stance, {-0.2, -0.1});
  }
}

TEST(ClampStepTarget, AllowedCrossing) {
  StepLimits cross = radial();
  cross.allow_crossing = true;
  for (const PlanarPose& X : kStances) {
    StepTarget t = clamp_in_stance({0.05, 0.2}, X, Foot::kLeft, cross);
    expect_flags(t, {false, false, false, false});
    expect_near(t.p_stance, {0.05, 0.2});
    // Distances still hold.
    t = clamp_in_stance({0.1, 0.05}, X, Foot::kLeft, cross);
    expect_flags(t, {true, false, true, false});
    expect_near(t.p_stance, Eigen::Vector2d(0.1, 0.05) * (0.12 / std::hypot(0.1, 0.05)));
    t = clamp_in_stance({0.0, 0.5}, X, Foot::kLeft, cross);
    expect_flags(t, {true, true, false, false});
    expect_near(t.p_stance, {0.0, 0.3});
    // Without permission the same target is held on the swing side.
    t = clamp_in_stance({0.05, 0.2}, X, Foot::kLeft);
    EXPECT_TRUE(t.crossing_active);
    EXPECT_LE(t.p_stance.y(), -0.1 + 1e-12);
  }
  // A negative lateral offset lets the foot cross by that much.
  StepLimits slight = radial();
  slight.min_lateral_offset_m = -0.02;
  const StepTarget t = clamp_in_stance({0.2, 0.05}, kStances[1], Foot::kLeft, slight);
  expect_flags(t, {true, false, false, true});
  expect_near(t.p_stance, {0.2, 0.02});
}

// In the stance frame: inside the reachable set of a left stance foot with default limits.
bool reachable(const Eigen::Vector2d& s, const StepLimits& l) {
  const double r = s.norm();
  return r <= l.max_step_length_m + 1e-9 && r >= l.min_feet_distance_m - 1e-9 &&
         (l.allow_crossing || s.y() <= -l.min_lateral_offset_m + 1e-9) &&
         s.x() <= l.max_forward_m + 1e-9 && s.x() >= -l.max_backward_m - 1e-9;
}

TEST(ClampStepTarget, ForwardAndBackwardReach) {
  const StepLimits limits;  // the defaults: 0.2 m forward and backward
  for (const PlanarPose& X : kStances) {
    // Straight back onto the reach lines, the lateral offset kept.
    StepTarget t = clamp_in_stance({0.25, -0.15}, X, Foot::kLeft, limits);
    expect_flags(t, {true, false, false, false});
    EXPECT_TRUE(t.reach_active);
    expect_near(t.p_stance, {0.2, -0.15});
    t = clamp_in_stance({-0.25, -0.15}, X, Foot::kLeft, limits);
    EXPECT_TRUE(t.reach_active);
    expect_near(t.p_stance, {-0.2, -0.15});
    // Beyond both the reach and the step length: the corner of the line x = 0.2 and the
    // 0.3 m circle, (0.2, -sqrt(0.3^2 - 0.2^2)).
    t = clamp_in_stance({0.3, -0.25}, X, Foot::kLeft, limits);
    expect_flags(t, {true, true, false, false});
    EXPECT_TRUE(t.reach_active);
    expect_near(t.p_stance, {0.2, -std::sqrt(0.09 - 0.04)});
    // Right stance foot, mirrored.
    t = clamp_in_stance({0.25, 0.15}, X, Foot::kRight, limits);
    expect_near(t.p_stance, {0.2, 0.15});
  }
}

TEST(ClampStepTarget, IsTheNearestReachablePoint) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  // Reachable sample points on a 2 mm grid.
  for (const int set : {0, 1, 2}) {
    // The annulus with and without the crossing line, and the defaults (the reach lines too).
    StepLimits limits = set < 2 ? radial() : StepLimits{};
    limits.allow_crossing = set == 1;
    std::vector<Eigen::Vector2d> grid;
    for (double x = -0.3; x <= 0.3; x += 0.002) {
      for (double y = -0.3; y <= 0.3; y += 0.002) {
        if (reachable({x, y}, limits)) grid.emplace_back(x, y);
      }
    }
    for (int n = 0; n < 300; ++n) {
      const Eigen::Vector2d s(u(rng), u(rng));
      const StepTarget t = clamp_in_stance(s, kStances[1], Foot::kLeft, limits);
      ASSERT_TRUE(t.valid);
      EXPECT_TRUE(reachable(t.p_stance, limits))
          << s.transpose() << " -> " << t.p_stance.transpose();
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& g : grid) best = std::min(best, (g - s).norm());
      EXPECT_LE((t.p_stance - s).norm(), best + 1e-9) << s.transpose();
      EXPECT_GE((t.p_stance - s).norm(), best - 0.003) << s.transpose();  // grid spacing
    }
  }
}

TEST(ClampStepTarget, InvalidInputs) {
  const PlanarPose X = kStances[1];
  // A NaN target: invalid, the fallback is beside the stance foot at the clearance.
  StepTarget t = clamp_step_target({kNaN, 0.0}, X, Foot::kLeft, {});
  EXPECT_FALSE(t.valid);
  expect_near(t.p_stance, {0.0, -0.12});
  expect_near(t.p_W, X.to_world({0.0, -0.12}));
  t = clamp_step_target({0.0, std::numeric_limits<double>::infinity()}, X, Foot::kRight, {});
  EXPECT_FALSE(t.valid);
  expect_near(t.p_stance, {0.0, 0.12});
  // Inconsistent limits: invalid, the stance position.
  StepLimits bad;
  bad.min_feet_distance_m = 0.4;  // above max_step_length_m
  t = clamp_step_target(X.to_world({0.0, -0.2}), X, Foot::kLeft, bad);
  EXPECT_FALSE(t.valid);
  expect_near(t.p_W, X.p_W);
  bad = StepLimits{};
  bad.min_lateral_offset_m = 0.35;  // the half plane misses the disc
  EXPECT_FALSE(clamp_step_target(X.to_world({0.0, -0.2}), X, Foot::kLeft, bad).valid);
  bad.allow_crossing = true;  // ... unless it is ignored
  EXPECT_TRUE(clamp_step_target(X.to_world({0.0, -0.2}), X, Foot::kLeft, bad).valid);
  bad = StepLimits{};
  bad.max_step_length_m = kNaN;
  EXPECT_FALSE(clamp_step_target(X.to_world({0.0, -0.2}), X, Foot::kLeft, bad).valid);
  bad = StepLimits{};
  bad.min_step_length_m = -0.1;
  EXPECT_FALSE(clamp_step_target(X.to_world({0.0, -0.2}), X, Foot::kLeft, bad).valid);
  bad = StepLimits{};
  bad.max_forward_m = 0.0;  // no reach forward
  EXPECT_FALSE(clamp_step_target(X.to_world({0.0, -0.2}), X, Foot::kLeft, bad).valid);
  // A bad stance pose.
  EXPECT_FALSE(clamp_step_target({0.0, -0.2}, PlanarPose{{0.0, 0.0}, kNaN}, Foot::kLeft, {}).valid);
}

TEST(PredictedStepTarget, LipAtTheTrigger) {
  // Left stance sole at (0, 0.07), yaw 0: x_foot = (0.025, 0.07).
  const PlanarPose X{{0.0, 0.07}, 0.0};
  CapturePointInputs in;
  in.icp_W = {0.03, 0.055};  // 5 mm ahead of and 15 mm right of the centre
  in.cop_W = {0.1, 0.1};     // ignored by the LIP
  in.omega0 = kOmega0;
  in.elapsed_s = 0.0;
  in.step_time_s = 0.55;
  const StepPlacement p =
      predicted_step_target(PlacementModel::kLip, in, kRect, X, Foot::kLeft, {});
  // Eq. 7: e^{2.321} (0.005, -0.015) + (0.025, 0.07) = (0.075929, -0.082788): 0.161 m, reachable.
  const Eigen::Vector2d expected(0.025 + 0.005 * kExp2321, 0.07 - 0.015 * kExp2321);
  expect_near(p.capture_point_W, expected);
  expect_near(p.capture_point_W, {0.07592927534956467, -0.08278782604868698});
  EXPECT_TRUE(p.target.valid);
  EXPECT_FALSE(p.target.clamped);
  expect_near(p.target.p_W, expected);
  expect_near(p.target.p_stance, expected - Eigen::Vector2d(0.025, 0.07));  // about the centre
  expect_near(p.swing_sole_W, expected - Eigen::Vector2d(0.025, 0.0));

  // Further out: clamped to 0.3 m from the stance centre, along the ray.
  in.icp_W = {0.03, 0.04};
  const StepPlacement far =
      predicted_step_target(PlacementModel::kLip, in, kRect, X, Foot::kLeft, {});
  const Eigen::Vector2d d(0.005 * kExp2321, -0.03 * kExp2321);
  expect_near(far.capture_point_W, Eigen::Vector2d(0.025, 0.07) + d);
  EXPECT_TRUE(far.target.max_length_active);
  expect_near(far.target.p_W, Eigen::Vector2d(0.025, 0.07) + 0.3 * d.normalized());

  // LIP later in the step: the remaining time, about the foot centre.
  in.icp_W = {0.03, 0.055};
  in.elapsed_s = 0.25;
  const StepPlacement later =
      predicted_step_target(PlacementModel::kLip, in, kRect, X, Foot::kLeft, {});
  expect_near(later.capture_point_W, {0.025 + 0.005 * kExp1266, 0.07 - 0.015 * kExp1266});
}

TEST(PredictedStepTarget, FlipDuringTheSwing) {
  const PlanarPose X{{0.1, 0.05}, 0.5};  // turned stance foot
  CapturePointInputs in;
  in.icp_W = X.to_world({0.03, -0.15});
  in.cop_W = X.to_world({0.04, -0.015});
  in.omega0 = kOmega0;
  in.elapsed_s = 0.25;
  in.step_time_s = 0.55;
  const StepPlacement p =
      predicted_step_target(PlacementModel::kFlip, in, kRect, X, Foot::kLeft, {});
  // Eq. 8: e^{1.266} (x_cp - x_cop) + x_cop.
  const Eigen::Vector2d expected = kExp1266 * (in.icp_W - in.cop_W) + in.cop_W;
  expect_near(p.capture_point_W, expected);
  // In the stance frame: (0.04, -0.015) + 3.54664 (-0.01, -0.135) = (0.004534, -0.493797): too
  // far, back to 0.3 m from the stance foot's centre (0.025, 0).
  const Eigen::Vector2d rel = X.to_sole(expected) - Eigen::Vector2d(0.025, 0.0);
  EXPECT_TRUE(p.target.valid);
  EXPECT_TRUE(p.target.max_length_active);
  expect_near(p.target.p_stance, 0.3 * rel.normalized());
  EXPECT_EQ(p.target.yaw_rad, 0.5);
  // The swing sole: the centre target minus the (mirrored) rectangle centre, turned with the foot.
  expect_near(p.swing_sole_W, p.target.p_W - Eigen::Rotation2Dd(0.5).toRotationMatrix() *
                                                 Eigen::Vector2d(0.025, 0.0));

  // A late landing (t > T): the prediction is the ICP now; here 0.1 m from the centre (too close
  // for the 0.12 m clearance).
  in.icp_W = X.to_world({0.025, -0.1});
  in.elapsed_s = 0.7;
  const StepPlacement late =
      predicted_step_target(PlacementModel::kFlip, in, kRect, X, Foot::kLeft, {});
  expect_near(late.capture_point_W, in.icp_W);
  EXPECT_TRUE(late.target.min_distance_active);
  expect_near(late.target.p_stance, {0.0, -0.12});

  // The physical box (asymmetric in y): the swing foot's box is the mirror image.
  const model::FootRectangle box = model::kFootBox[0];
  in.elapsed_s = 0.0;
  in.icp_W = X.to_world({0.0265, -0.01});
  const StepPlacement on_box =
      predicted_step_target(PlacementModel::kFlip, in, box, X, Foot::kLeft, {});
  expect_near(on_box.swing_sole_W, on_box.target.p_W - Eigen::Rotation2Dd(0.5).toRotationMatrix() *
                                                           Eigen::Vector2d(0.0265, -0.005));
}

TEST(PredictedStepTarget, InvalidPredictionIsReported) {
  const PlanarPose X{{0.0, 0.07}, 0.0};
  CapturePointInputs in;
  in.icp_W = {0.03, 0.04};
  in.omega0 = 0.0;
  EXPECT_FALSE(
      predicted_step_target(PlacementModel::kLip, in, kRect, X, Foot::kLeft, {}).target.valid);
  in.omega0 = kOmega0;
  in.cop_W = {kNaN, 0.0};
  EXPECT_FALSE(
      predicted_step_target(PlacementModel::kFlip, in, kRect, X, Foot::kLeft, {}).target.valid);
  EXPECT_TRUE(
      predicted_step_target(PlacementModel::kLip, in, kRect, X, Foot::kLeft, {}).target.valid);
  in.elapsed_s = kNaN;
  EXPECT_FALSE(
      predicted_step_target(PlacementModel::kLip, in, kRect, X, Foot::kLeft, {}).target.valid);
}

TEST(FootPlacement, NoHeap) {
  if (!icub::testing::kAllocationCountingAvailable) GTEST_SKIP() << "no malloc counting here";
  const PlanarPose X{{0.1, 0.05}, 0.5};
  StepLimits limits;
  CapturePointInputs in;
  in.omega0 = kOmega0;
  double sink = 0.0;
  const icub::testing::AllocationGuard guard;
  for (int k = 0; k < 100000; ++k) {
    const double a = 1e-3 * k;
    limits.allow_crossing = (k % 7) == 0;
    in.icp_W = X.to_world({0.3 * std::cos(a), 0.3 * std::sin(1.3 * a)});
    in.cop_W = X.to_world({0.02 * std::sin(a), 0.0});
    in.elapsed_s = 0.6 * std::fmod(a, 1.0);
    const PlacementModel model = (k % 2) ? PlacementModel::kLip : PlacementModel::kFlip;
    sink += predicted_step_target(model, in, kRect, X, Foot::kLeft, limits).target.p_W.sum();
    sink += clamp_step_target(in.icp_W, X, Foot::kRight, limits).p_W.sum();
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace icub::control
