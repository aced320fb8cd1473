// The minimum-jerk filter of the CoM reference: step response against the minimum-jerk profile
// (control/min_jerk.hpp) and ctrlLib's design point, zero steady-state error, continuity when
// the input jumps, reset, the exact discretisation against a fine integration of the continuous
// system, non-finite inputs and parameters, no heap.
#include "control/min_jerk_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "control/min_jerk.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

using Vec3 = Eigen::Vector3d;
using Filter = MinJerkFilter<Vec3>;
constexpr double kT = 0.3;    // s, a CoM-reference smoothing time
constexpr double kDt = 1e-3;  // s, the controller period

// The continuous system integrated with RK4 at h, the input u held: x = (p, v, a) of one
// component.
Eigen::Vector3d rk4(const Eigen::Vector3d& x0, double u, double duration, double h, double T) {
  const Eigen::Matrix3d A = MinJerkFilterCoefficients::state_matrix(T);
  const Eigen::Vector3d B = MinJerkFilterCoefficients::input_matrix(T);
  auto f = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return A * x + B * u; };
  Eigen::Vector3d x = x0;
  const int n = static_cast<int>(std::lround(duration / h));
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                          k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

TEST(MinJerkFilter, StepResponseApproximatesTheMinimumJerkProfile) {
  // Tolerance: the filter is linear and time-invariant, so it cannot stop at T as the profile
  // does; ctrlLib tuned it to reach 90% at T (its design point, checked below), which puts its
  // step response up to 0.146 of the step behind the profile of the same T, near t = 0.85 T (the
  // continuous system's own difference, not a discretisation error: the same at 100 Hz). So the
  // position must stay within 0.15 of the step of the profile over [0, 3T], and the velocity
  // within 0.65 / T (0.62 / T at its worst: the filter's velocity peak is lower and later).
  for (double dt : {1e-3, 1e-2}) {
    Filter filter(kT, dt);
    ASSERT_TRUE(filter.valid());
    const Vec3 from(0.1, -0.2, 0.5), to(0.15, -0.3, 0.48);
    const Vec3 d = to - from;
    filter.reset(from);
    double max_dp = 0.0, max_dv = 0.0, s_at_T = 0.0, max_s = 0.0;
    const int n = static_cast<int>(std::lround(3.0 * kT / dt));
    for (int k = 1; k <= n; ++k) {
      const auto& out = filter.step(to);
      const double t = k * dt;
      const MinJerkProfile m = min_jerk(t, kT);
      for (int i = 0; i < 3; ++i) {
        const double s = (out.p[i] - from[i]) / d[i];
        max_dp = std::max(max_dp, std::abs(s - m.s));
        max_dv = std::max(max_dv, std::abs(out.v[i] / d[i] - m.ds));
        max_s = std::max(max_s, s);
        if (k == static_cast<int>(std::lround(kT / dt))) s_at_T = s;
      }
    }
    std::printf("dt %g: max |s - s_minjerk| %.4f, max |ds - ds_minjerk| T %.3f, s(T) %.5f\n", dt,
                max_dp, max_dv * kT, s_at_T);
    EXPECT_LT(max_dp, 0.15);
    EXPECT_LT(max_dv * kT, 0.65);
    EXPECT_NEAR(s_at_T, 0.9, 1e-3);  // ctrlLib's "90% of the steady-state value at t = T"
    EXPECT_LT(max_s, 1.0);           // no overshoot
  }
}

TEST(MinJerkFilter, StepResponseIsThatOfThreeEqualLags) {
  // ctrlLib's denominator is (s + p)^3, p = c / 3 = 5.32232 / T: the unit step response is
  // 1 - e^-x (1 + x + x^2 / 2), x = p t, velocity p e^-x x^2 / 2, acceleration
  // p^2 e^-x (x - x^2 / 2). The sampled filter must give them to rounding.
  for (double dt : {1e-3, 1e-2}) {
    MinJerkFilter<Eigen::Matrix<double, 1, 1>> filter(kT, dt);
    filter.reset(Eigen::Matrix<double, 1, 1>(0.0));
    const double p = MinJerkFilterCoefficients::kC / (3.0 * kT);
    double worst = 0.0;
    for (int k = 1; k <= static_cast<int>(std::lround(10.0 * kT / dt)); ++k) {
      const auto& out = filter.step(Eigen::Matrix<double, 1, 1>(1.0));
      const double x = p * k * dt, e = std::exp(-x);
      worst = std::max({worst, std::abs(out.p[0] - (1.0 - e * (1.0 + x + 0.5 * x * x))),
                        std::abs(out.v[0] - p * e * 0.5 * x * x) * kT,
                        std::abs(out.a[0] - p * p * e * (x - 0.5 * x * x)) * kT * kT});
    }
    EXPECT_LT(worst, 1e-12) << "dt " << dt;
  }
}

TEST(MinJerkFilter, StartsAtRestAndSettlesWithoutSteadyStateError) {
  Filter filter(kT, kDt);
  const Vec3 from(0.0, 1.0, -2.0), to(1.0, -3.0, 0.25);
  filter.reset(from);
  // First step from rest: position, velocity, acceleration move by the input matrix only,
  // O(dt^3), O(dt^2), O(dt) of the jump (zero initial velocity and acceleration, like the profile).
  const auto& first = filter.step(to);
  const double a = MinJerkFilterCoefficients::kA / (kT * kT * kT);
  for (int i = 0; i < 3; ++i) {
    const double jump = std::abs(to[i] - from[i]);
    EXPECT_LE(std::abs(first.p[i] - from[i]), a * kDt * kDt * kDt / 6.0 * jump * (1 + 1e-9));
    EXPECT_LE(std::abs(first.v[i]), a * kDt * kDt / 2.0 * jump * (1 + 1e-9));
    EXPECT_LE(std::abs(first.a[i]), a * kDt * jump * (1 + 1e-9));
  }
  for (int k = 1; k < static_cast<int>(20.0 * kT / kDt); ++k) filter.step(to);
  EXPECT_LT((filter.output().p - to).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT(filter.output().v.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(filter.output().a.cwiseAbs().maxCoeff(), 1e-12);
  std::printf("after 20 T: |p - u| %.1e, |v| %.1e, |a| %.1e\n",
              (filter.output().p - to).cwiseAbs().maxCoeff(),
              filter.output().v.cwiseAbs().maxCoeff(), filter.output().a.cwiseAbs().maxCoeff());
}

TEST(MinJerkFilter, OutputStaysContinuousWhenTheInputJumps) {
  // The input jumps every 50 ms (random targets within +-0.1), in the middle of the motion. A
  // continuous output changes per step in proportion to the period: the largest per-step change
  // of p, v and a at dt / 10 is a tenth of that at dt (a jump in the output would not shrink).
  // And within a step the acceleration changes by at most dt times the largest jerk of the
  // continuous system, a (u - p) - b v - c acc at the step's ends.
  auto largest_changes = [](double dt) {
    Filter filter(kT, dt);
    filter.reset(Vec3::Zero());
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    Vec3 target = Vec3::Zero();
    Eigen::Vector3d largest = Eigen::Vector3d::Zero();
    const int per_jump = static_cast<int>(std::lround(0.05 / dt));
    const double a = MinJerkFilterCoefficients::kA / (kT * kT * kT);
    const double b = MinJerkFilterCoefficients::kB / (kT * kT);
    const double c = MinJerkFilterCoefficients::kC / kT;
    for (int k = 0; k < 40 * per_jump; ++k) {
      if (k % per_jump == 0) target = Vec3(u(rng), u(rng), u(rng));
      const MinJerkFilterOutput<Vec3> before = filter.output();
      const auto& after = filter.step(target);
      largest[0] = std::max(largest[0], (after.p - before.p).cwiseAbs().maxCoeff());
      largest[1] = std::max(largest[1], (after.v - before.v).cwiseAbs().maxCoeff());
      largest[2] = std::max(largest[2], (after.a - before.a).cwiseAbs().maxCoeff());
      const Vec3 jerk0 = a * (target - before.p) - b * before.v - c * before.a;
      const Vec3 jerk1 = a * (target - after.p) - b * after.v - c * after.a;
      const Vec3 bound = dt * jerk0.cwiseAbs().cwiseMax(jerk1.cwiseAbs());
      EXPECT_TRUE(((after.a - before.a).cwiseAbs().array() <= 1.01 * bound.array()).all())
          << k << ": " << (after.a - before.a).transpose() << " vs " << bound.transpose();
    }
    return largest;
  };
  const Eigen::Vector3d coarse = largest_changes(1e-3), fine = largest_changes(1e-4);
  std::printf("largest per-step change at 1 ms: p %.2e v %.2e a %.2e; at 0.1 ms: %.2e %.2e %.2e\n",
              coarse[0], coarse[1], coarse[2], fine[0], fine[1], fine[2]);
  for (int i = 0; i < 3; ++i) EXPECT_LT(fine[i], 0.11 * coarse[i]) << i;
}

TEST(MinJerkFilter, ResetSetsTheStateAndHoldsThere) {
  Filter filter(kT, kDt);
  filter.reset(Vec3(1.0, 2.0, 3.0));
  for (int k = 0; k < 100; ++k) filter.step(Vec3(-1.0, 0.0, 4.0));
  // Reset mid-motion: the state is what was given, and from there the filter behaves like a new
  // one reset to the same state, bit for bit.
  const Vec3 p(0.3, -0.1, 0.2), v(0.5, 0.0, -0.2), a(-1.0, 2.0, 0.0);
  filter.reset(p, v, a);
  EXPECT_EQ(filter.output().p, p);
  EXPECT_EQ(filter.output().v, v);
  EXPECT_EQ(filter.output().a, a);
  EXPECT_EQ(filter.input(), p);
  Filter fresh(kT, kDt);
  fresh.reset(p, v, a);
  for (int k = 0; k < 200; ++k) {
    const Vec3 u(std::sin(0.01 * k), 0.1, -0.2);
    const auto& x = filter.step(u);
    const auto& y = fresh.step(u);
    ASSERT_EQ(x.p, y.p);
    ASSERT_EQ(x.v, y.v);
    ASSERT_EQ(x.a, y.a);
  }
  // At rest on its input it stays there.
  filter.reset(p);
  for (int k = 0; k < 1000; ++k) filter.step(p);
  EXPECT_LT((filter.output().p - p).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(filter.output().v.cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT(filter.output().a.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(MinJerkFilter, DiscretisationMatchesAFineIntegrationOfTheContinuousSystem) {
  // Random held inputs, one per period, from a moving state; the continuous system integrated
  // with RK4 at period / 1000 (the poles are about 5.5 / T, so |lambda| h <= 5.5e-4 and RK4's
  // local error (lambda h)^5 / 120 < 1e-18) must agree with the exact zero-order-hold
  // discretisation to rounding, at 1 kHz and at the 100 Hz profile, for a short and a long T.
  for (double T : {0.1, 0.3, 1.5}) {
    for (double dt : {1e-3, 1e-2}) {
      MinJerkFilter<Eigen::Matrix<double, 1, 1>> filter(T, dt);
      Eigen::Vector3d x(0.2, -0.5, 3.0);
      filter.reset(Eigen::Matrix<double, 1, 1>(x[0]), Eigen::Matrix<double, 1, 1>(x[1]),
                   Eigen::Matrix<double, 1, 1>(x[2]));
      std::mt19937_64 rng(42);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      double worst = 0.0;
      for (int k = 0; k < 200; ++k) {
        const double input = u(rng);
        x = rk4(x, input, dt, dt / 1000.0, T);
        const auto& out = filter.step(Eigen::Matrix<double, 1, 1>(input));
        // Each state scaled by its natural size for a unit input: 1, 1/T, 1/T^2.
        worst = std::max({worst, std::abs(out.p[0] - x[0]), std::abs(out.v[0] - x[1]) * T,
                          std::abs(out.a[0] - x[2]) * T * T});
      }
      EXPECT_LT(worst, 1e-12) << "T " << T << " dt " << dt;
    }
  }
}

TEST(MinJerkFilter, IgnoresNonFiniteInputsAndRejectsBadParameters) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Filter filter(kT, kDt), reference(kT, kDt);
  filter.reset(Vec3::Zero());
  reference.reset(Vec3::Zero());
  for (int k = 0; k < 300; ++k) {
    const Vec3 u(1.0, 2.0, 3.0);
    const Vec3 given = (k % 7 == 3) ? Vec3(kNaN, 0.0, 0.0) : u;  // the last finite input is held
    ASSERT_EQ(filter.step(given).p, reference.step(u).p);
  }
  EXPECT_TRUE(filter.output().p.allFinite());

  for (double bad : {0.0, -0.1, kNaN, std::numeric_limits<double>::infinity()}) {
    Filter f1(bad, kDt), f2(kT, bad);
    EXPECT_FALSE(f1.valid());
    EXPECT_FALSE(f2.valid());
    f1.reset(Vec3::Zero());
    const auto& out = f1.step(Vec3(1.0, 2.0, 3.0));
    EXPECT_EQ(out.p, Vec3(1.0, 2.0, 3.0));  // passes through
    EXPECT_EQ(out.v, Vec3::Zero());
  }
}

TEST(MinJerkFilter, MatrixExponentialOfADiagonalisableMatrix) {
  // exp(V D V^-1) = V exp(D) V^-1, with entries large enough to need the squarings.
  Eigen::Matrix3d V;
  V << 1.0, 0.5, -0.2, 0.1, 1.0, 0.3, -0.4, 0.2, 1.0;
  const Eigen::Vector3d d(-30.0, -2.0, 0.7);
  const Eigen::Matrix3d M = V * d.asDiagonal() * V.inverse();
  const Eigen::Matrix3d expected =
      V * Eigen::Vector3d(std::exp(d[0]), std::exp(d[1]), std::exp(d[2])).asDiagonal() *
      V.inverse();
  EXPECT_LT((matrix_exponential<3>(M) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(MinJerkFilter, DoesNotAllocate) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  Filter filter(kT, kDt);
  filter.reset(Vec3::Zero());
  double sink = 0.0;
  const testing::EigenMallocForbidden no_eigen_malloc;
  const testing::AllocationGuard guard;
  for (int k = 0; k < 10000; ++k) {
    sink += filter.step(Vec3(std::sin(1e-3 * k), 0.0, 1.0)).a.sum();
    if (k % 1000 == 0) filter.reset(Vec3::Zero());
  }
  const std::size_t allocations = guard.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace icub::control
