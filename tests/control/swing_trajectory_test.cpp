// The swing-foot reference: boundary conditions, the apex, continuity while the target moves
// (the FLIP refinement moves it every tick), the freeze before landing, the late descent.
#include "control/swing_trajectory.hpp"

#include <random>

#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

constexpr double kDt = 0.001;

TEST(SwingTrajectory, QuinticMeetsItsBoundaryConditions) {
  const Eigen::Vector2d p0(0.1, -0.2), v0(0.3, 0.1), a0(-1.0, 2.0), pf(0.4, 0.05);
  Eigen::Vector2d p, v, a;
  quintic_to_rest(p0, v0, a0, pf, 0.4, 0.0, p, v, a);
  EXPECT_LT((p - p0).norm(), 1e-15);
  EXPECT_LT((v - v0).norm(), 1e-15);
  EXPECT_LT((a - a0).norm(), 1e-15);
  quintic_to_rest(p0, v0, a0, pf, 0.4, 0.4, p, v, a);
  EXPECT_LT((p - pf).norm(), 1e-12);
  EXPECT_LT(v.norm(), 1e-11);
  EXPECT_LT(a.norm(), 1e-10);
  // Velocity is the derivative of position (central difference at mid-horizon).
  Eigen::Vector2d pp, pm, tmp1, tmp2;
  quintic_to_rest(p0, v0, a0, pf, 0.4, 0.2 + 1e-6, pp, tmp1, tmp2);
  quintic_to_rest(p0, v0, a0, pf, 0.4, 0.2 - 1e-6, pm, tmp1, tmp2);
  quintic_to_rest(p0, v0, a0, pf, 0.4, 0.2, p, v, a);
  EXPECT_LT(((pp - pm) / 2e-6 - v).norm(), 1e-7);
}

TEST(SwingTrajectory, LiftsToTheApexAndLandsOnAFixedTarget) {
  SwingConfig cfg;
  SwingTrajectory swing(cfg);
  const Eigen::Vector3d start(0.0, -0.1, 0.0105), target(0.2, -0.15, 0.0105);
  swing.start(start, target);
  double apex = -1.0, t_apex = 0.0;
  const int n = static_cast<int>(std::lround(cfg.step_time_s / kDt));
  for (int k = 0; k < n; ++k) {
    const SwingSample& s = swing.advance(kDt, target);
    if (s.p.z() > apex) {
      apex = s.p.z();
      t_apex = swing.time_s();
    }
  }
  EXPECT_NEAR(apex - start.z(), cfg.swing_height_m, 1e-6);
  EXPECT_NEAR(t_apex, 0.5 * cfg.step_time_s, 2 * kDt);
  EXPECT_LT((swing.sample().p - target).norm(), 1e-9);
  EXPECT_LT(swing.sample().v.norm(), 1e-6);
}

// A step of its own time, then shortened mid-swing: it lands on the target at the new time, at
// rest, its position and velocity continuous through the change.
TEST(SwingTrajectory, LandsAtAShorterTimeWhenShortenedMidSwing) {
  SwingConfig cfg;
  SwingTrajectory swing(cfg);
  const Eigen::Vector3d start(0.0, -0.1, 0.0105), target(0.0, -0.35, 0.0105);
  swing.start(start, target, 0.5);
  EXPECT_DOUBLE_EQ(swing.step_time_s(), 0.5);
  SwingSample before;
  for (int k = 0; k < 100; ++k) before = swing.advance(kDt, target);  // 0.1 s
  swing.shorten(0.05);  // not after the freeze: ignored
  EXPECT_DOUBLE_EQ(swing.step_time_s(), 0.5);
  swing.shorten(0.3);
  EXPECT_DOUBLE_EQ(swing.step_time_s(), 0.3);
  const SwingSample& after = swing.advance(kDt, target);
  EXPECT_LT((after.p - before.p).norm(), 2.0 * kDt * (before.v.norm() + 1.0));
  EXPECT_LT((after.v - before.v).norm(), 2.0 * kDt * (before.a.norm() + 50.0));
  while (swing.time_s() < 0.3 - 0.5 * kDt) swing.advance(kDt, target);
  EXPECT_LT((swing.sample().p - target).norm(), 1e-9);
  EXPECT_LT(swing.sample().v.norm(), 1e-6);
}

TEST(SwingTrajectory, StaysContinuousWhileTheTargetMoves) {
  SwingConfig cfg;
  SwingTrajectory swing(cfg);
  const Eigen::Vector3d start(0.0, -0.1, 0.0105);
  Eigen::Vector3d target(0.15, -0.12, 0.0105);
  swing.start(start, target);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> jitter(0.0, 0.002);
  SwingSample prev = swing.sample();
  double max_dp = 0.0, max_dv = 0.0, max_a = 0.0;
  const int n = static_cast<int>(std::lround(cfg.step_time_s / kDt));
  for (int k = 0; k < n; ++k) {
    // The target drifts 10 cm over the step (a refined prediction) with 2 mm noise per tick.
    target.x() += 0.1 / n + jitter(rng);
    target.y() += jitter(rng);
    const SwingSample& s = swing.advance(kDt, target);
    max_dp = std::max(max_dp, (s.p - prev.p).norm());
    max_dv = std::max(max_dv, (s.v - prev.v).norm());
    max_a = std::max(max_a, s.a.head<2>().norm());
    prev = s;
  }
  std::printf(
      "moving target: max step %.3f mm/tick, max velocity step %.4f m/s/tick, max "
      "horizontal acceleration %.1f m/s^2\n",
      max_dp * 1e3, max_dv, max_a);
  EXPECT_LT(max_dp, 2e-3) << "no position jumps (2 m/s at most)";
  EXPECT_LT(max_dv, 0.05) << "no velocity jumps (50 m/s^2 at most)";
  EXPECT_LT((swing.sample().p - swing.target()).norm(), 1e-9) << "lands on the frozen target";
}

TEST(SwingTrajectory, FreezesTheTargetBeforeLanding) {
  SwingConfig cfg;
  SwingTrajectory swing(cfg);
  swing.start(Eigen::Vector3d(0.0, -0.1, 0.0), Eigen::Vector3d(0.2, -0.1, 0.0));
  const int n = static_cast<int>(std::lround(cfg.step_time_s / kDt));
  for (int k = 0; k < n; ++k) {
    const double t = (k + 1) * kDt;
    const Eigen::Vector3d moved(t > 0.5 ? 0.5 : 0.2, -0.1, 0.0);  // jumps within the freeze
    swing.advance(kDt, moved);
  }
  EXPECT_NEAR(swing.target().x(), 0.2, 1e-12) << "changes within the last 80 ms are ignored";
  EXPECT_NEAR(swing.sample().p.x(), 0.2, 1e-9);
}

TEST(SwingTrajectory, KeepsDescendingAfterALateTouchdown) {
  SwingConfig cfg;
  SwingTrajectory swing(cfg);
  const Eigen::Vector3d target(0.2, -0.1, 0.0105);
  swing.start(Eigen::Vector3d(0.0, -0.1, 0.0105), target);
  double prev_v = 0.0, max_dv = 0.0;
  for (int k = 0; k < 800; ++k) {  // 250 ms past T
    const SwingSample& s = swing.advance(kDt, target);
    max_dv = std::max(max_dv, std::abs(s.v.z() - prev_v));
    prev_v = s.v.z();
  }
  EXPECT_NEAR(swing.sample().v.z(), -cfg.late_descent_mps, 1e-12);
  EXPECT_LT(swing.sample().p.z(), target.z() - 0.005);
  EXPECT_LT(max_dv, 0.01) << "the descent starts without a velocity jump";
  EXPECT_LT((swing.sample().p.head<2>() - target.head<2>()).norm(), 1e-9);
}

TEST(SwingTrajectory, IgnoresNonFiniteTargetsAndDoesNotAllocate) {
  SwingTrajectory swing;
  swing.start(Eigen::Vector3d(0.0, -0.1, 0.0), Eigen::Vector3d(0.2, -0.1, 0.0));
  const Eigen::Vector3d bad(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  testing::AllocationGuard guard;
  for (int k = 0; k < 600; ++k) swing.advance(kDt, bad);
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(swing.sample().p.allFinite());
  EXPECT_NEAR(swing.target().x(), 0.2, 1e-12);
}

}  // namespace
}  // namespace icub::control
