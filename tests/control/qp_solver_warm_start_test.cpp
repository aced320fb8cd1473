// control/qp_solver.hpp's warm start on a controller-like sequence of problems (same optimum,
// fewer iterations, reset) and no heap allocation in solve.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "control/qp_solver.hpp"
#include "tests/control/qp_test_problems.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::control::qp_test {
namespace {

// Ticks of a slowly varying problem: the wanted wrench sweeps sideways and pitches forward and
// back (so friction, CoP and f_min rows enter and leave), the feet yaw slowly.
template <int Feet>
void warm_sequence(int ticks, double& max_dx, long& it_warm, long& it_cold, int& set_changes) {
  using S = QpSolver<6 * Feet, 12 * Feet>;
  S warm;
  typename S::Settings cs;
  cs.warm_start = false;
  S cold(cs);
  Rng rng(99 + Feet);
  std::vector<Foot> feet = random_feet(rng, Feet);
  std::vector<double> f_max(Feet, kInf);
  if (Feet == 2) f_max[1] = 250.0;
  std::vector<int> last_set;
  for (int t = 0; t < ticks; ++t) {
    const double s = 1e-3 * t;  // seconds at 1 kHz
    Eigen::Matrix<double, 6, 1> r;
    r << 40.0 * std::sin(3.0 * s), 25.0 * std::sin(2.1 * s + 0.5),
        kMass * kGravity * (0.7 + 0.65 * std::sin(1.1 * s)), 6.0 * std::sin(2.7 * s),
        10.0 * std::sin(1.9 * s + 1.0), 2.0 * std::sin(3.3 * s);
    for (int k = 0; k < Feet; ++k) {
      const double yaw = 0.2 * std::sin(0.5 * s + k);
      feet[static_cast<std::size_t>(k)].R =
          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    const Problem P = contact_problem(Feet, feet, r, 1e-5, 1e-3, f_max);
    const Ours w = solve_with(warm, P);
    const Ours c = solve_with(cold, P);
    ASSERT_EQ(w.status, QpStatus::kOptimal) << "tick " << t;
    ASSERT_EQ(c.status, QpStatus::kOptimal) << "tick " << t;
    max_dx =
        std::max(max_dx, (w.x - c.x).cwiseAbs().maxCoeff() / (1.0 + c.x.cwiseAbs().maxCoeff()));
    EXPECT_NEAR(w.objective, c.objective, 1e-10 * (1.0 + std::abs(c.objective))) << "tick " << t;
    it_warm += w.iterations;
    it_cold += c.iterations;
    std::vector<int> set = c.active;
    std::sort(set.begin(), set.end());
    if (set != last_set) ++set_changes;
    last_set = set;
  }
}

TEST(QpSolverWarmStart, SameOptimumFewerIterations) {
  constexpr int kTicks = 4000;
  double dx6 = 0.0, dx12 = 0.0;
  long w6 = 0, c6 = 0, w12 = 0, c12 = 0;
  int ch6 = 0, ch12 = 0;
  warm_sequence<1>(kTicks, dx6, w6, c6, ch6);
  warm_sequence<2>(kTicks, dx12, w12, c12, ch12);
  std::printf(
      "[qp-warm] 6 vars: %d ticks, %d active-set changes, iterations warm %.3f cold %.3f, "
      "max |dx| %.3g\n",
      kTicks, ch6, static_cast<double>(w6) / kTicks, static_cast<double>(c6) / kTicks, dx6);
  std::printf(
      "[qp-warm] 12 vars: %d ticks, %d active-set changes, iterations warm %.3f cold %.3f, "
      "max |dx| %.3g\n",
      kTicks, ch12, static_cast<double>(w12) / kTicks, static_cast<double>(c12) / kTicks, dx12);
  EXPECT_LE(dx6, 1e-10);
  EXPECT_LE(dx12, 1e-10);
  EXPECT_LE(w6, c6);
  EXPECT_LE(w12, c12);
  EXPECT_GT(ch6, 2);  // the sequence does move the active set
  EXPECT_GT(ch12, 2);
}

TEST(QpSolverWarmStart, ResetAndSameProblem) {
  Rng rng(5);
  const Problem P = random_contact_problem(rng, 2, ContactCase::kFeasible);
  QpSolver<12, 24> qp;
  const Ours first = solve_with(qp, P);
  ASSERT_EQ(first.status, QpStatus::kOptimal);
  const Ours again = solve_with(qp, P);  // warm: the remembered rows are the answer
  EXPECT_EQ(again.iterations, static_cast<int>(again.active.size()));
  EXPECT_LE(again.iterations, first.iterations);
  EXPECT_LE((again.x - first.x).cwiseAbs().maxCoeff(),
            1e-10 * (1.0 + first.x.cwiseAbs().maxCoeff()));
  qp.reset_warm_start();
  const Ours reset = solve_with(qp, P);
  EXPECT_EQ(reset.iterations, first.iterations);
  EXPECT_EQ(reset.x, first.x);  // a reset solver is a cold one, bit for bit
}

// ---------------------------------------------------------------------------------------------
// No heap allocation in solve.

template <int N, int M>
std::size_t allocations_over(const std::vector<Problem>& problems, int solves, int& optimal) {
  using S = QpSolver<N, M>;
  struct Fixed {
    typename S::MatN H;
    typename S::VecN g;
    typename S::MatMN C;
    typename S::VecM b;
  };
  std::vector<Fixed> fixed;
  for (const Problem& P : problems) fixed.push_back({P.H, P.g, P.C, P.b});
  auto qp = std::make_unique<S>();
  optimal = 0;
  std::size_t count = 0;
  {
    const testing::EigenMallocForbidden no_eigen_malloc;
    const testing::AllocationGuard guard;
    for (int k = 0; k < solves; ++k) {
      const Fixed& f = fixed[static_cast<std::size_t>(k) % fixed.size()];
      if (qp->solve(f.H, f.g, f.C, f.b) == QpStatus::kOptimal) ++optimal;
    }
    count = guard.count();
  }
  return count;
}

TEST(QpSolverRealTime, NoHeapAllocation) {
  // Feasible and infeasible contact problems of both shapes. Debug builds (also the sanitised
  // one) additionally forbid Eigen's allocations (EIGEN_RUNTIME_NO_MALLOC: an assert on any).
  Rng rng(11);
  std::vector<Problem> one, two;
  for (int k = 0; k < 100; ++k) {
    one.push_back(random_contact_problem(
        rng, 1, k % 10 == 0 ? ContactCase::kUpperBelowMin : ContactCase::kFeasible));
    two.push_back(random_contact_problem(
        rng, 2, k % 10 == 0 ? ContactCase::kDemand : ContactCase::kFeasible));
  }
  int opt6 = 0, opt12 = 0;
  const std::size_t n6 = allocations_over<6, 12>(one, 1000, opt6);
  const std::size_t n12 = allocations_over<12, 24>(two, 1000, opt12);
  EXPECT_EQ(opt6, 900);
  EXPECT_EQ(opt12, 900);
  if (!testing::kAllocationCountingAvailable) {
    GTEST_SKIP() << "malloc counting is unavailable under the sanitizers (only Eigen's "
                    "EIGEN_RUNTIME_NO_MALLOC check ran)";
  }
  EXPECT_EQ(n6, 0u);
  EXPECT_EQ(n12, 0u);
}

}  // namespace
}  // namespace icub::control::qp_test
