// control/qp_solver.hpp on hand-checked problems: analytic optima, active bounds and rows,
// duplicated and scaled rows, infeasible sets, zero rows, invalid input, the iteration limit.
// The batched check against cvxopt is in qp_solver_cvxopt_test.cpp; warm start and the heap in
// qp_solver_warm_start_test.cpp.
#include "control/qp_solver.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace icub::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(QpSolver, StatusNames) {
  EXPECT_STREQ(qp_status_name(QpStatus::kOptimal), "optimal");
  EXPECT_STREQ(qp_status_name(QpStatus::kInfeasible), "infeasible");
  EXPECT_STREQ(qp_status_name(QpStatus::kIterationLimit), "iteration limit");
  EXPECT_STREQ(qp_status_name(QpStatus::kInvalidInput), "invalid input");
}

TEST(QpSolver, UnconstrainedMinimum) {
  // H = [4 1; 1 3], g = (1, 2): x = -H^-1 g = -(1/11) (3 - 2, -1 + 8) = (-1/11, -7/11).
  using S = QpSolver<2, 2>;
  S::MatN H;
  H << 4, 1, 1, 3;
  const S::VecN g(1, 2);
  S::MatMN C;
  C << 1, 0, 0, 1;
  const S::VecM b(kInf, 5.0);  // the first row is ignored, the second inactive
  S qp;
  ASSERT_EQ(qp.solve(H, g, C, b), QpStatus::kOptimal);
  EXPECT_NEAR(qp.x()(0), -1.0 / 11.0, 1e-15);
  EXPECT_NEAR(qp.x()(1), -7.0 / 11.0, 1e-15);
  EXPECT_EQ(qp.num_active(), 0);
  EXPECT_EQ(qp.iterations(), 0);
  EXPECT_EQ(qp.multipliers(), S::VecM::Zero());
  EXPECT_NEAR(qp.objective(), 0.5 * g.dot(qp.x()), 1e-15);  // at the minimum: 1/2 g^T x
}

TEST(QpSolver, OneActiveBound) {
  // min 1/2 |x|^2 - x1 - x2 s.t. x1 <= 0.5: x = (0.5, 1), lambda = 0.5, objective -0.875.
  using S = QpSolver<2, 1>;
  const S::MatN H = S::MatN::Identity();
  const S::VecN g(-1, -1);
  S::MatMN C;
  C << 1, 0;
  S::VecM b;
  b << 0.5;
  S qp;
  ASSERT_EQ(qp.solve(H, g, C, b), QpStatus::kOptimal);
  EXPECT_NEAR(qp.x()(0), 0.5, 1e-15);
  EXPECT_NEAR(qp.x()(1), 1.0, 1e-15);
  ASSERT_EQ(qp.num_active(), 1);
  EXPECT_EQ(qp.active(0), 0);
  EXPECT_NEAR(qp.multipliers()(0), 0.5, 1e-15);
  EXPECT_NEAR(qp.objective(), -0.875, 1e-15);
  EXPECT_EQ(qp.iterations(), 1);
}

TEST(QpSolver, TwoActiveRowsAnalytic) {
  // min 1/2 |x - a|^2, a = (1, 2, 3), s.t. x1 + x2 + x3 <= 3, x3 <= 1, x1 >= -10, and a scaled
  // row (4 x3 <= 4 duplicates x3 <= 1 only after scaling: absent here). KKT: x = a - l1 (1,1,1) -
  // l2 e3, x3 = 1, sum x = 3: l1 = 0.5, l2 = 1.5, x = (0.5, 1.5, 1).
  using S = QpSolver<3, 3>;
  const S::MatN H = S::MatN::Identity();
  const S::VecN a(1, 2, 3);
  const S::VecN g = -a;
  S::MatMN C;
  C << 1, 1, 1, 0, 0, 1, -1, 0, 0;
  const S::VecM b(3, 1, 10);
  S qp;
  ASSERT_EQ(qp.solve(H, g, C, b), QpStatus::kOptimal);
  EXPECT_NEAR((qp.x() - S::VecN(0.5, 1.5, 1.0)).cwiseAbs().maxCoeff(), 0.0, 1e-14);
  EXPECT_NEAR(qp.multipliers()(0), 0.5, 1e-14);
  EXPECT_NEAR(qp.multipliers()(1), 1.5, 1e-14);
  EXPECT_EQ(qp.multipliers()(2), 0.0);
  EXPECT_EQ(qp.num_active(), 2);
  // Stationarity with the multipliers as returned.
  EXPECT_LT((H * qp.x() + g + C.transpose() * qp.multipliers()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(QpSolver, GeneralMetricAnalytic) {
  // min 1/2 x^T diag(2, 8) x s.t. x1 + x2 >= 1: x = (0.8, 0.2), lambda = 1.6, objective 0.8.
  using S = QpSolver<2, 1>;
  S::MatN H = S::MatN::Zero();
  H.diagonal() << 2, 8;
  S::MatMN C;
  C << -1, -1;
  S::VecM b;
  b << -1;
  S qp;
  ASSERT_EQ(qp.solve(H, S::VecN::Zero(), C, b), QpStatus::kOptimal);
  EXPECT_NEAR(qp.x()(0), 0.8, 1e-15);
  EXPECT_NEAR(qp.x()(1), 0.2, 1e-15);
  EXPECT_NEAR(qp.multipliers()(0), 1.6, 1e-14);
  EXPECT_NEAR(qp.objective(), 0.8, 1e-15);
}

TEST(QpSolver, DuplicateAndScaledRows) {
  // The bound x1 <= 0.5 of OneActiveBound three times: as is, duplicated, and scaled by 4.
  // Same x; the rows' multipliers (for the rows as given) add up to the single one: l0 + l1 +
  // 4 l2 = 0.5, each >= 0. Also a degenerate vertex: three rows through (0.5, 1) in 2-D.
  using S = QpSolver<2, 6>;
  const S::MatN H = S::MatN::Identity();
  const S::VecN g(-1, -2);  // unconstrained minimum (1, 2)
  S::MatMN C;
  C << 1, 0,  // x1 <= 0.5
      1, 0,   // duplicate
      4, 0,   // scaled duplicate
      0, 1,   // x2 <= 1
      1, 1,   // x1 + x2 <= 1.5, through the same vertex
      1, 1;   // and again
  const S::VecM b(0.5, 0.5, 2.0, 1.0, 1.5, 1.5);
  S qp;
  ASSERT_EQ(qp.solve(H, g, C, b), QpStatus::kOptimal);
  EXPECT_NEAR(qp.x()(0), 0.5, 1e-14);
  EXPECT_NEAR(qp.x()(1), 1.0, 1e-14);
  EXPECT_GE(qp.multipliers().minCoeff(), 0.0);
  EXPECT_LE(qp.num_active(), 2);  // independent normals only
  EXPECT_LT((H * qp.x() + g + C.transpose() * qp.multipliers()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(qp.objective(), 0.5 * (0.25 + 1.0) - 0.5 - 2.0, 1e-14);
}

TEST(QpSolver, InfeasiblePair) {
  // x1 <= -1 and x1 >= 1.
  using S = QpSolver<2, 2>;
  const S::MatN H = S::MatN::Identity();
  S::MatMN C;
  C << 1, 0, -1, 0;
  const S::VecM b(-1, -1);
  S qp;
  EXPECT_EQ(qp.solve(H, S::VecN(0.3, 0.1), C, b), QpStatus::kInfeasible);
  EXPECT_EQ(qp.status(), QpStatus::kInfeasible);
  EXPECT_TRUE(qp.x().allFinite());
  EXPECT_TRUE(qp.multipliers().allFinite());
  EXPECT_GE(qp.multipliers().minCoeff(), 0.0);
}

TEST(QpSolver, InfeasibleTriangle) {
  // Three half-planes in 2-D with no common point, no two of them parallel: x1 >= 1, x2 >= 1,
  // x1 + x2 <= 1. Detected with a full active set (q = N), not by a dependent pair.
  using S = QpSolver<2, 3>;
  const S::MatN H = S::MatN::Identity();
  S::MatMN C;
  C << -1, 0, 0, -1, 1, 1;
  const S::VecM b(-1, -1, 1);
  S qp;
  EXPECT_EQ(qp.solve(H, S::VecN::Zero(), C, b), QpStatus::kInfeasible);
  EXPECT_TRUE(qp.x().allFinite());
}

TEST(QpSolver, ZeroRow) {
  using S = QpSolver<2, 1>;
  const S::MatN H = S::MatN::Identity();
  const S::MatMN C = S::MatMN::Zero();
  S qp;
  S::VecM b;
  b << 1.0;  // 0 <= 1: ignored
  EXPECT_EQ(qp.solve(H, S::VecN(1, 1), C, b), QpStatus::kOptimal);
  EXPECT_NEAR(qp.x()(0), -1.0, 1e-15);
  b << -1.0;  // 0 <= -1: infeasible
  EXPECT_EQ(qp.solve(H, S::VecN(1, 1), C, b), QpStatus::kInfeasible);
  EXPECT_TRUE(qp.x().allFinite());
}

TEST(QpSolver, InvalidInput) {
  using S = QpSolver<2, 1>;
  const S::MatN I = S::MatN::Identity();
  S::MatMN C;
  C << 1, 0;
  S::VecM b;
  b << 0.5;
  const S::VecN g(-1, -1);
  S qp;
  ASSERT_EQ(qp.solve(I, g, C, b), QpStatus::kOptimal);

  S::MatN H = I;
  H(1, 1) = -1.0;  // indefinite
  EXPECT_EQ(qp.solve(H, g, C, b), QpStatus::kInvalidInput);
  EXPECT_EQ(qp.x(), S::VecN::Zero());
  EXPECT_EQ(qp.num_active(), 0);
  EXPECT_EQ(qp.objective(), 0.0);
  H(1, 1) = 0.0;  // singular
  EXPECT_EQ(qp.solve(H, g, C, b), QpStatus::kInvalidInput);
  H(1, 1) = 1e-17;  // numerically singular
  EXPECT_EQ(qp.solve(H, g, C, b), QpStatus::kInvalidInput);
  H = I;
  H(0, 1) = 0.5;  // not symmetric
  EXPECT_EQ(qp.solve(H, g, C, b), QpStatus::kInvalidInput);
  H = I;
  H(0, 1) = kNaN;
  EXPECT_EQ(qp.solve(H, g, C, b), QpStatus::kInvalidInput);
  EXPECT_EQ(qp.solve(I, S::VecN(kNaN, 0), C, b), QpStatus::kInvalidInput);
  EXPECT_EQ(qp.solve(I, S::VecN(kInf, 0), C, b), QpStatus::kInvalidInput);
  S::MatMN Cbad = C;
  Cbad(0, 1) = kInf;
  EXPECT_EQ(qp.solve(I, g, Cbad, b), QpStatus::kInvalidInput);
  S::VecM bbad;
  bbad << kNaN;
  EXPECT_EQ(qp.solve(I, g, C, bbad), QpStatus::kInvalidInput);
  bbad << -kInf;
  EXPECT_EQ(qp.solve(I, g, C, bbad), QpStatus::kInvalidInput);
  EXPECT_EQ(qp.status(), QpStatus::kInvalidInput);
  EXPECT_TRUE(qp.x().allFinite());
  // And the solver recovers.
  EXPECT_EQ(qp.solve(I, g, C, b), QpStatus::kOptimal);
  EXPECT_NEAR(qp.x()(0), 0.5, 1e-15);
}

TEST(QpSolver, IterationLimit) {
  // TwoActiveRowsAnalytic needs two additions: with max_iterations = 1 the solve stops after
  // the first, with a finite, dual feasible iterate.
  using S = QpSolver<3, 3>;
  const S::MatN H = S::MatN::Identity();
  const S::VecN g(-1, -2, -3);
  S::MatMN C;
  C << 1, 1, 1, 0, 0, 1, -1, 0, 0;
  const S::VecM b(3, 1, 10);
  S::Settings settings;
  settings.max_iterations = 1;
  S qp(settings);
  EXPECT_EQ(qp.solve(H, g, C, b), QpStatus::kIterationLimit);
  EXPECT_EQ(qp.iterations(), 1);
  EXPECT_TRUE(qp.x().allFinite());
  EXPECT_GE(qp.multipliers().minCoeff(), 0.0);
  EXPECT_LT((H * qp.x() + g + C.transpose() * qp.multipliers()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(qp.objective(), 0.5 * qp.x().squaredNorm() + g.dot(qp.x()), 1e-14);
  settings.max_iterations = 0;
  S qp0(settings);
  EXPECT_EQ(qp0.solve(H, g, C, b), QpStatus::kIterationLimit);
  EXPECT_EQ(qp0.x(), -g);  // the unconstrained minimum
}

}  // namespace
}  // namespace icub::control
