// Capture-point geometry (paper eq. 7 and 8, docs/design.md, targets) against hand-computed values.
#include "control/capture_point.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

constexpr double kOmega0 = 4.22;  // 1/s, docs/design.md, targets
// Hand values: e^{4.22 * 0.55} = e^{2.321} and e^{4.22 * 0.3} = e^{1.266}.
constexpr double kExp2321 = 10.185855069912932;
constexpr double kExp1266 = 3.5466376009821214;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void expect_near(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x(), b.x(), tol) << a.transpose() << " vs " << b.transpose();
  EXPECT_NEAR(a.y(), b.y(), tol) << a.transpose() << " vs " << b.transpose();
}

TEST(CapturePoint, Omega0AndInstantaneousCapturePoint) {
  EXPECT_NEAR(omega0_of(0.55), 4.22331192742895, 1e-12);  // sqrt(9.81 / 0.55)
  EXPECT_NEAR(omega0_of(0.5, 9.0), std::sqrt(18.0), 1e-12);
  EXPECT_TRUE(std::isnan(omega0_of(0.0)));
  EXPECT_TRUE(std::isnan(omega0_of(-0.5)));
  EXPECT_TRUE(std::isnan(omega0_of(kNaN)));
  EXPECT_TRUE(std::isnan(omega0_of(0.5, 0.0)));

  // (0.1, -0.02) + (0.2, 0.422) / 4.22 = (0.1 + 0.0473934, -0.02 + 0.1).
  expect_near(instantaneous_capture_point({0.1, -0.02}, {0.2, 0.422}, kOmega0),
              {0.1 + 0.2 / 4.22, 0.08});
  expect_near(instantaneous_capture_point({0.3, 0.4}, {0.0, 0.0}, kOmega0), {0.3, 0.4});
  EXPECT_FALSE(instantaneous_capture_point({0.1, 0.0}, {0.1, 0.0}, 0.0).allFinite());
  EXPECT_FALSE(instantaneous_capture_point({0.1, 0.0}, {0.1, 0.0}, -1.0).allFinite());
}

TEST(CapturePoint, LipPredictionEq7) {
  EXPECT_NEAR(std::exp(kOmega0 * 0.55), kExp2321, 1e-12);
  // x_cp0 - x_foot = (0.005, -0.05); times 10.18586 plus the foot (0.025, 0).
  const Eigen::Vector2d x_foot(0.025, 0.0);
  expect_near(lip_capture_point_at({0.03, -0.05}, x_foot, kOmega0, 0.55),
              {0.07592927534956467, -0.5092927534956466});
  expect_near(lip_capture_point_at({0.03, -0.05}, x_foot, kOmega0, 0.55),
              {0.025 + 0.005 * kExp2321, -0.05 * kExp2321});
  // T = 0: the ICP itself; negative T is taken as 0; the ICP on the foot stays there.
  expect_near(lip_capture_point_at({0.03, -0.05}, x_foot, kOmega0, 0.0), {0.03, -0.05});
  expect_near(lip_capture_point_at({0.03, -0.05}, x_foot, kOmega0, -0.2), {0.03, -0.05});
  expect_near(lip_capture_point_at(x_foot, x_foot, kOmega0, 0.55), x_foot);
  EXPECT_FALSE(lip_capture_point_at({0.03, -0.05}, x_foot, 0.0, 0.55).allFinite());
}

TEST(CapturePoint, FlipRefinementEq8) {
  const Eigen::Vector2d x_cp(0.04, -0.06), x_cop(0.03, -0.01);
  // t = 0.25 of T = 0.55: e^{4.22 * 0.3} (x_cp - x_cop) + x_cop = 3.54664 (0.01, -0.05) + x_cop.
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, 0.25),
              {0.06546637600982122, -0.18733188004910606});
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, 0.25),
              {0.03 + 0.01 * kExp1266, -0.01 - 0.05 * kExp1266});
  // t = 0 is eq. 7 with the CoP for the foot.
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, 0.0),
              lip_capture_point_at(x_cp, x_cop, kOmega0, 0.55));
  // t = T and a late landing (t > T): clamped to T, the prediction is the ICP now.
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, 0.55), x_cp);
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, 0.8), x_cp);
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, 1e6), x_cp);
  // t < 0: clamped to 0.
  expect_near(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, -0.1),
              {0.03 + 0.01 * kExp2321, -0.01 - 0.05 * kExp2321});
  EXPECT_FALSE(flip_capture_point_at(x_cp, x_cop, kOmega0, 0.55, kNaN).allFinite());
  EXPECT_FALSE(flip_capture_point_at(x_cp, x_cop, 0.0, 0.55, 0.1).allFinite());
  EXPECT_FALSE(flip_capture_point_at({kNaN, 0.0}, x_cop, kOmega0, 0.55, 0.1).allFinite());
}

TEST(CapturePoint, CapturabilityBoundsMatchDesignFigures) {
  constexpr double m = 33.06, r_max = 0.02, l_max = 0.3;
  // J0 = 33.06 * 4.22 * 0.02 = 2.790264 N s.
  EXPECT_NEAR(j0_balance_bound(m, kOmega0, r_max), 2.790264, 1e-9);
  EXPECT_NEAR(j0_balance_bound(m, kOmega0, r_max), 2.8, 0.05);  // docs/design.md: about 2.8
  // J1 = 139.5132 (0.02 + 0.3 / 10.18586) = 6.899292 N s at T = 0.55.
  EXPECT_NEAR(j1_one_step_bound(m, kOmega0, r_max, l_max, 0.55),
              m * kOmega0 * (r_max + l_max / kExp2321), 1e-12);
  EXPECT_NEAR(j1_one_step_bound(m, kOmega0, r_max, l_max, 0.55), 6.89929163810459, 1e-9);
  EXPECT_NEAR(j1_one_step_bound(m, kOmega0, r_max, l_max, 0.55), 6.9, 0.05);  // about 6.9
  // T = 0.3: 139.5132 (0.02 + 0.3 / 3.54664) = 14.59129 N s (docs/design.md rounds to about 14.5).
  EXPECT_NEAR(j1_one_step_bound(m, kOmega0, r_max, l_max, 0.3), 14.591289283330319, 1e-9);
  EXPECT_NEAR(j1_one_step_bound(m, kOmega0, r_max, l_max, 0.3), 14.5, 0.1);
  // No step time: the whole step counts, J1 = m w0 (r_max + l_max).
  EXPECT_NEAR(j1_one_step_bound(m, kOmega0, r_max, l_max, 0.0), m * kOmega0 * 0.32, 1e-12);
}

TEST(CapturePoint, PlanarPoseAndFootCentre) {
  const PlanarPose X{{0.3, -0.2}, 0.7};
  const Eigen::Vector2d p_sole(0.1, 0.05);
  const Eigen::Vector2d p_W = X.to_world(p_sole);
  const Eigen::Vector2d expected =
      Eigen::Vector2d(0.3, -0.2) + Eigen::Rotation2Dd(0.7).toRotationMatrix() * p_sole;
  expect_near(p_W, expected, 1e-15);
  expect_near(X.to_sole(p_W), p_sole, 1e-15);
  EXPECT_TRUE(X.finite());
  EXPECT_FALSE((PlanarPose{{0.0, kNaN}, 0.0}).finite());
  EXPECT_FALSE((PlanarPose{{0.0, 0.0}, std::numeric_limits<double>::infinity()}).finite());

  // The control rectangle's centre is 2.5 cm ahead of the sole origin.
  const model::FootRectangle rect{-0.05, 0.10, -0.02, 0.02};
  expect_near(foot_centre_W(rect, X), X.to_world({0.025, 0.0}), 1e-15);
  expect_near(foot_centre_W(rect, PlanarPose{}), {0.025, 0.0}, 1e-15);

  // Yaw of a tilted sole: the twist about z, Rz(yaw) Rx(roll) Ry(pitch) -> yaw.
  for (const double yaw : {0.0, 0.7, -2.5, 3.0}) {
    model::Se3 X_WSole;
    X_WSole.R = (Eigen::AngleAxisd(yaw, model::Vec3::UnitZ()) *
                 Eigen::AngleAxisd(0.1, model::Vec3::UnitX()))
                    .toRotationMatrix();
    X_WSole.p = model::Vec3(0.4, -0.3, 0.01);
    const PlanarPose planar = planar_pose_of(X_WSole);
    EXPECT_NEAR(planar.yaw_rad, yaw, 1e-12);
    expect_near(planar.p_W, {0.4, -0.3}, 0.0);
  }
}

TEST(CapturePoint, NoHeap) {
  if (!icub::testing::kAllocationCountingAvailable) GTEST_SKIP() << "no malloc counting here";
  double sink = 0.0;
  const icub::testing::AllocationGuard guard;
  for (int k = 0; k < 10000; ++k) {
    const double t = 1e-4 * k;
    const Eigen::Vector2d icp = instantaneous_capture_point({t, -t}, {0.1, 0.2}, omega0_of(0.55));
    sink += lip_capture_point_at(icp, {0.0, 0.0}, kOmega0, 0.55).sum();
    sink += flip_capture_point_at(icp, {0.01, 0.0}, kOmega0, 0.55, t).sum();
    sink += j1_one_step_bound(33.06, kOmega0, 0.02, 0.3, t) + j0_balance_bound(33.06, kOmega0, t);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace icub::control
