// control/qp_solver.hpp: hand-checked problems, the batched check against cvxopt on >= 10,000
// contact-wrench and random problems (issue [M3]'s acceptance), warm start, and no heap.
//
// The batched check writes every problem to one file, runs tests/control/qp_cvxopt_check.py once
// (cvxopt 1.3's interior-point qp at 1e-12 tolerances), and for each problem cvxopt solves takes
// its active set, solves the equality-constrained KKT system on that set exactly (complete
// orthogonal decomposition, dynamic sizes: tests/ may use them) and requires our objective to
// match that exact objective, plus our own KKT conditions. Problems built infeasible must be
// 'primal infeasible' for cvxopt and kInfeasible for us.
#include "control/qp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

#ifndef ICUB_PYTHON3
#define ICUB_PYTHON3 ""
#endif
#ifndef ICUB_QP_CVXOPT_SCRIPT
#error "ICUB_QP_CVXOPT_SCRIPT must name tests/control/qp_cvxopt_check.py"
#endif

namespace icub::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Hand-checked problems.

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

// ---------------------------------------------------------------------------------------------
// Problem generators: the controller's contact-wrench QPs and random ones.

struct Problem {
  int n = 0;
  int m = 0;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd C;
  Eigen::VectorXd b;
  bool feasible = true;  // by construction
  const char* kind = "";
};

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  double normal(double sigma) { return std::normal_distribution<double>(0.0, sigma)(engine_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::mt19937_64 engine_;
};

constexpr double kMass = 33.0;
constexpr double kGravity = 9.81;
constexpr double kMu = 1.0 / 3.0;
constexpr double kFMin = 10.0;
constexpr double kXMin = -0.05;
constexpr double kXMax = 0.10;
constexpr double kYMin = -0.02;
constexpr double kYMax = 0.02;
constexpr double kTorsion = 1.0 / 75.0;

Eigen::Matrix3d skew(const Eigen::Vector3d& p) {
  Eigen::Matrix3d S;
  S << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  return S;
}

// Yaw within +-0.3 rad, tilt within +-0.05 rad.
Eigen::Matrix3d random_rotation(Rng& rng, double yaw_max = 0.3, double tilt_max = 0.05) {
  return (Eigen::AngleAxisd(rng.uniform(-yaw_max, yaw_max), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rng.uniform(-tilt_max, tilt_max), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rng.uniform(-tilt_max, tilt_max), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// One foot's 12 rows on the wrench (f, tau) in its contact frame, at rows row.., columns col..:
// friction pyramid (4), f_z >= f_min, f_z <= f_max (b = +inf when unused), CoP rectangle (4),
// torsion (2).
void foot_rows(double f_max, Eigen::MatrixXd& C, Eigen::VectorXd& b, int row, int col) {
  enum { fx, fy, fz, tx, ty, tz };
  auto set = [&](int k, std::initializer_list<std::pair<int, double>> coeffs, double rhs) {
    for (const auto& [j, v] : coeffs) C(row + k, col + j) = v;
    b(row + k) = rhs;
  };
  set(0, {{fx, 1.0}, {fz, -kMu}}, 0.0);
  set(1, {{fx, -1.0}, {fz, -kMu}}, 0.0);
  set(2, {{fy, 1.0}, {fz, -kMu}}, 0.0);
  set(3, {{fy, -1.0}, {fz, -kMu}}, 0.0);
  set(4, {{fz, -1.0}}, -kFMin);
  set(5, {{fz, 1.0}}, f_max);
  set(6, {{ty, -1.0}, {fz, -kXMax}}, 0.0);  // x_cop = -tau_y / f_z <= x_max
  set(7, {{ty, 1.0}, {fz, kXMin}}, 0.0);    // x_cop >= x_min
  set(8, {{tx, 1.0}, {fz, -kYMax}}, 0.0);   // y_cop = tau_x / f_z <= y_max
  set(9, {{tx, -1.0}, {fz, kYMin}}, 0.0);   // y_cop >= y_min
  set(10, {{tz, 1.0}, {fz, -kTorsion}}, 0.0);
  set(11, {{tz, -1.0}, {fz, -kTorsion}}, 0.0);
}

enum class ContactCase { kFeasible, kNearBound, kUpperBelowMin, kDemand };

// The momentum QP of one or two feet: min |A f - r|^2 + f^T W f, H = 2 (A^T A + W),
// g = -2 A^T r, with A's 6x6 block per foot [R 0; skew(p) R  R] and r around (0, 0, m g, 0...).
struct Foot {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;  // CoM to contact point
};

Problem contact_problem(int feet, const std::vector<Foot>& geometry,
                        const Eigen::Matrix<double, 6, 1>& r, double w_force, double w_moment,
                        const std::vector<double>& f_max) {
  Problem P;
  P.n = 6 * feet;
  P.m = 12 * feet;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, P.n);
  Eigen::VectorXd w(P.n);
  for (int k = 0; k < feet; ++k) {
    const Foot& f = geometry[static_cast<std::size_t>(k)];
    A.block(0, 6 * k, 3, 3) = f.R;
    A.block(3, 6 * k, 3, 3) = skew(f.p) * f.R;
    A.block(3, 6 * k + 3, 3, 3) = f.R;
    w.segment(6 * k, 3).setConstant(w_force);
    w.segment(6 * k + 3, 3).setConstant(w_moment);
  }
  P.H = 2.0 * (A.transpose() * A);
  P.H.diagonal() += 2.0 * w;
  P.H = 0.5 * (P.H + P.H.transpose()).eval();
  P.g = -2.0 * A.transpose() * r;
  P.C = Eigen::MatrixXd::Zero(P.m, P.n);
  P.b = Eigen::VectorXd::Zero(P.m);
  for (int k = 0; k < feet; ++k)
    foot_rows(f_max[static_cast<std::size_t>(k)], P.C, P.b, 12 * k, 6 * k);
  return P;
}

std::vector<Foot> random_feet(Rng& rng, int feet) {
  std::vector<Foot> out;
  for (int k = 0; k < feet; ++k) {
    const double side = feet == 1 ? rng.uniform(-1.0, 1.0) : (k == 0 ? 1.0 : -1.0);
    out.push_back({random_rotation(rng),
                   Eigen::Vector3d(rng.uniform(-0.06, 0.06), 0.07 * side + rng.uniform(-0.02, 0.02),
                                   -rng.uniform(0.45, 0.55))});
  }
  return out;
}

Eigen::Matrix<double, 6, 1> random_wrench(Rng& rng) {
  // Perturbations of a few to a hundred N and up to tens of N m; sometimes a light vertical load
  // (f_min active) or a heavy one (f_max active).
  const double sf = rng.log_uniform(3.0, 100.0);
  const double sm = rng.log_uniform(0.5, 20.0);
  Eigen::Matrix<double, 6, 1> r;
  r << rng.normal(sf), rng.normal(sf), kMass * kGravity * rng.uniform(0.05, 1.6) + rng.normal(sf),
      rng.normal(sm), rng.normal(sm), rng.normal(sm);
  return r;
}

Problem random_contact_problem(Rng& rng, int feet, ContactCase c) {
  const std::vector<Foot> geometry = random_feet(rng, feet);
  const Eigen::Matrix<double, 6, 1> r = random_wrench(rng);
  const double w_force = rng.log_uniform(1e-6, 1e-4);
  const double w_moment = rng.log_uniform(1e-6, 1e-2);
  std::vector<double> f_max(static_cast<std::size_t>(feet), kInf);
  for (auto& f : f_max) {
    if (rng.chance(0.4)) f = rng.uniform(1.05 * kFMin, 400.0);
  }
  Problem P;
  switch (c) {
    case ContactCase::kFeasible:
      P = contact_problem(feet, geometry, r, w_force, w_moment, f_max);
      P.kind = feet == 1 ? "contact1" : "contact2";
      break;
    case ContactCase::kNearBound:  // f_max within 2..10 % above f_min: feasible, tight
      f_max[static_cast<std::size_t>(rng.integer(0, feet - 1))] = kFMin * rng.uniform(1.02, 1.1);
      P = contact_problem(feet, geometry, r, w_force, w_moment, f_max);
      P.kind = feet == 1 ? "contact1-near" : "contact2-near";
      break;
    case ContactCase::kUpperBelowMin:  // f_z <= f_max < f_min on one foot
      f_max[static_cast<std::size_t>(rng.integer(0, feet - 1))] = rng.uniform(-5.0, 0.9 * kFMin);
      P = contact_problem(feet, geometry, r, w_force, w_moment, f_max);
      P.feasible = false;
      P.kind = feet == 1 ? "contact1-fmax<fmin" : "contact2-fmax<fmin";
      break;
    case ContactCase::kDemand: {  // a demand row the bounded normal forces cannot meet
      for (auto& f : f_max) f = rng.uniform(2.0 * kFMin, 200.0);
      P = contact_problem(feet, geometry, r, w_force, w_moment, f_max);
      const int row = 12 * feet - 1;  // replaces the last torsion row
      P.C.row(row).setZero();
      if (feet == 1) {  // f_x >= D > mu f_max >= mu f_z >= |f_x|
        P.C(row, 0) = -1.0;
        P.b(row) = -kMu * f_max[0] * rng.uniform(1.02, 2.0);
      } else {  // f_z1 + f_z2 >= D > f_max1 + f_max2
        P.C(row, 2) = -1.0;
        P.C(row, 8) = -1.0;
        P.b(row) = -(f_max[0] + f_max[1]) * rng.uniform(1.02, 2.0);
      }
      P.feasible = false;
      P.kind = feet == 1 ? "contact1-demand" : "contact2-demand";
      break;
    }
  }
  return P;
}

// A random strictly convex QP with m = 2n rows of mixed scales, feasible around a point x_f
// (some rows exactly through it, some duplicated, some ignored), or with a Farkas-infeasible
// subset: rows whose combination with weights y > 0 is 0 while y^T b < 0.
Problem random_problem(Rng& rng, int n, bool infeasible) {
  Problem P;
  P.n = n;
  P.m = 2 * n;
  const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return rng.normal(1.0); });
  P.H = B.transpose() * B;
  P.H.diagonal().array() += rng.log_uniform(1e-4, 1.0);
  P.H = 0.5 * (P.H + P.H.transpose()).eval();
  P.g = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.normal(rng.log_uniform(0.1, 10.0)); });
  P.C.resize(P.m, n);
  P.b.resize(P.m);
  const Eigen::VectorXd x_f = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.normal(1.0); });
  for (int i = 0; i < P.m; ++i) {
    const double scale = rng.log_uniform(1e-2, 1e2);
    P.C.row(i) = scale * Eigen::RowVectorXd::NullaryExpr(n, [&] { return rng.normal(1.0); });
    const double slack = rng.chance(0.15) ? 0.0 : scale * rng.uniform(0.0, 2.0);
    P.b(i) = P.C.row(i).dot(x_f) + slack;
    if (rng.chance(0.05)) P.b(i) = kInf;
  }
  for (int i = 1; i < P.m; ++i) {
    if (rng.chance(0.05)) {  // duplicate of an earlier row, possibly scaled
      const int j = rng.integer(0, i - 1);
      const double s = rng.chance(0.5) ? 1.0 : rng.uniform(0.5, 3.0);
      P.C.row(i) = s * P.C.row(j);
      P.b(i) = s * P.b(j);
    }
  }
  P.kind = n == 6 ? "random6" : "random12";
  if (infeasible) {
    const int k = rng.integer(2, std::min(n + 1, P.m));
    std::vector<int> rows(static_cast<std::size_t>(P.m));
    for (int i = 0; i < P.m; ++i) rows[static_cast<std::size_t>(i)] = i;
    for (int i = 0; i < k; ++i)
      std::swap(rows[static_cast<std::size_t>(i)],
                rows[static_cast<std::size_t>(rng.integer(i, P.m - 1))]);
    Eigen::RowVectorXd sum_c = Eigen::RowVectorXd::Zero(n);
    double sum_b = 0.0;
    for (int i = 0; i + 1 < k; ++i) {
      const int row = rows[static_cast<std::size_t>(i)];
      if (!std::isfinite(P.b(row))) P.b(row) = P.C.row(row).dot(x_f) + 1.0;
      const double y = rng.uniform(0.1, 1.0);
      sum_c += y * P.C.row(row);
      sum_b += y * P.b(row);
    }
    const int last = rows[static_cast<std::size_t>(k - 1)];
    const double y_last = rng.uniform(0.1, 1.0);
    const double margin = rng.uniform(0.05, 1.0) * (1.0 + std::abs(sum_b));
    P.C.row(last) = -sum_c / y_last;
    P.b(last) = -(sum_b + margin) / y_last;
    P.feasible = false;
    P.kind = n == 6 ? "random6-farkas" : "random12-farkas";
  }
  return P;
}

std::vector<Problem> batch_problems() {
  Rng rng(20240611);
  std::vector<Problem> out;
  for (int feet = 1; feet <= 2; ++feet) {
    for (int k = 0; k < 3500; ++k)
      out.push_back(random_contact_problem(rng, feet, ContactCase::kFeasible));
    for (int k = 0; k < 300; ++k)
      out.push_back(random_contact_problem(rng, feet, ContactCase::kNearBound));
    for (int k = 0; k < 200; ++k)
      out.push_back(random_contact_problem(rng, feet, ContactCase::kUpperBelowMin));
    for (int k = 0; k < 200; ++k)
      out.push_back(random_contact_problem(rng, feet, ContactCase::kDemand));
  }
  for (int n : {6, 12}) {
    for (int k = 0; k < 700; ++k) out.push_back(random_problem(rng, n, false));
    for (int k = 0; k < 200; ++k) out.push_back(random_problem(rng, n, true));
  }
  // Interleave the kinds so that the warm-started chain below jumps between unrelated problems.
  std::shuffle(out.begin(), out.end(), std::mt19937_64(7));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Our solution of a problem, through the fixed-size solver of its shape.

struct Ours {
  QpStatus status = QpStatus::kInvalidInput;
  Eigen::VectorXd x;
  Eigen::VectorXd lambda;
  double objective = 0.0;
  int iterations = 0;
  std::vector<int> active;
};

template <int N, int M>
Ours solve_with(QpSolver<N, M>& qp, const Problem& P) {
  using S = QpSolver<N, M>;
  const typename S::MatN H = P.H;
  const typename S::VecN g = P.g;
  const typename S::MatMN C = P.C;
  const typename S::VecM b = P.b;
  Ours o;
  o.status = qp.solve(H, g, C, b);
  o.x = qp.x();
  o.lambda = qp.multipliers();
  o.objective = qp.objective();
  o.iterations = qp.iterations();
  for (int k = 0; k < qp.num_active(); ++k) o.active.push_back(qp.active(k));
  return o;
}

struct Solvers {
  QpSolver<6, 12> cold6{cold_settings<6, 12>()};
  QpSolver<12, 24> cold12{cold_settings<12, 24>()};
  QpSolver<6, 12> warm6;
  QpSolver<12, 24> warm12;

  template <int N, int M>
  static typename QpSolver<N, M>::Settings cold_settings() {
    typename QpSolver<N, M>::Settings s;
    s.warm_start = false;
    return s;
  }
  Ours cold(const Problem& P) { return P.n == 6 ? solve_with(cold6, P) : solve_with(cold12, P); }
  Ours warm(const Problem& P) { return P.n == 6 ? solve_with(warm6, P) : solve_with(warm12, P); }
};

// KKT measures of a solution, each relative to the scale of the terms it sums.
struct Kkt {
  double stationarity = 0.0;     // |H x + g + C^T l|_inf / |(|H||x| + |g| + |C^T||l|)|_inf
  double primal = 0.0;           // max_i (C_i x - b_i) / (|b_i| + |C_i||x|), over finite b_i
  double dual = 0.0;             // max(0, -min l)
  double complementarity = 0.0;  // max over l_i > 0 of |b_i - C_i x| / (|b_i| + |C_i||x|)
};

Kkt kkt(const Problem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& l) {
  Kkt k;
  const Eigen::VectorXd res = P.H * x + P.g + P.C.transpose() * l;
  const Eigen::VectorXd scale =
      P.H.cwiseAbs() * x.cwiseAbs() + P.g.cwiseAbs() + P.C.transpose().cwiseAbs() * l.cwiseAbs();
  k.stationarity = res.cwiseAbs().maxCoeff() / std::max(scale.maxCoeff(), 1e-300);
  for (int i = 0; i < P.m; ++i) {
    if (!std::isfinite(P.b(i))) continue;
    const double s = std::abs(P.b(i)) + P.C.row(i).cwiseAbs().dot(x.cwiseAbs()) + 1e-300;
    const double v = P.C.row(i).dot(x) - P.b(i);
    k.primal = std::max(k.primal, v / s);
    if (l(i) > 0.0) k.complementarity = std::max(k.complementarity, std::abs(v) / s);
  }
  k.dual = std::max(0.0, -l.minCoeff());
  return k;
}

// The exact optimum on a given active set: [H C_A^T; C_A 0] [x; l] = [-g; b_A], solved by a
// complete orthogonal decomposition (dependent active rows with consistent b are fine).
double exact_objective(const Problem& P, const std::vector<int>& act, Eigen::VectorXd& x,
                       double& kkt_residual) {
  const int n = P.n;
  const int k = static_cast<int>(act.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
  Eigen::VectorXd rhs(n + k);
  K.topLeftCorner(n, n) = P.H;
  rhs.head(n) = -P.g;
  for (int j = 0; j < k; ++j) {
    const int i = act[static_cast<std::size_t>(j)];
    K.block(0, n + j, n, 1) = P.C.row(i).transpose();
    K.block(n + j, 0, 1, n) = P.C.row(i);
    rhs(n + j) = P.b(i);
  }
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
  const Eigen::VectorXd sol = cod.solve(rhs);
  kkt_residual = (K * sol - rhs).cwiseAbs().maxCoeff() /
                 std::max(1.0, (K.cwiseAbs() * sol.cwiseAbs() + rhs.cwiseAbs()).maxCoeff());
  x = sol.head(n);
  return 0.5 * x.dot(P.H * x) + P.g.dot(x);
}

// ---------------------------------------------------------------------------------------------
// The batched check against cvxopt.

void write_problems(const std::string& path, const std::vector<Problem>& problems) {
  std::vector<double> buf;
  buf.push_back(static_cast<double>(problems.size()));
  for (const Problem& P : problems) {
    buf.push_back(P.n);
    buf.push_back(P.m);
    for (int i = 0; i < P.n; ++i)
      for (int j = 0; j < P.n; ++j) buf.push_back(P.H(i, j));
    for (int i = 0; i < P.n; ++i) buf.push_back(P.g(i));
    for (int i = 0; i < P.m; ++i)
      for (int j = 0; j < P.n; ++j) buf.push_back(P.C(i, j));
    for (int i = 0; i < P.m; ++i) buf.push_back(P.b(i));
  }
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(buf.data()),
          static_cast<std::streamsize>(buf.size() * sizeof(double)));
}

// cvxopt's answer for one problem (see qp_cvxopt_check.py).
struct Reference {
  // 0 optimal, 1 infeasible (phase-1 LP), 3 converged 'unknown', 4 feasible (phase-1 LP) but qp
  // failed, 5 failed
  int status = 5;
  int iterations = 0;
  double tolerance = 0.0;  // qp's abstol = reltol = feastol for this problem
  double objective = 0.0;
  double t_star = 0.0;       // phase-1 value (infeasible: > 0)
  double certificate = 0.0;  // Farkas certificate residual max |c^T y|, unit rows
  Eigen::VectorXd x, z;
  std::vector<int> active;
  bool solved() const { return status == 0 || status == 3; }
};

bool read_results(const std::string& path, const std::vector<Problem>& problems,
                  std::vector<Reference>& out) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return false;
  const auto bytes = static_cast<std::size_t>(f.tellg());
  std::vector<double> buf(bytes / sizeof(double));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(buf.data()),
         static_cast<std::streamsize>(buf.size() * sizeof(double)));
  std::size_t pos = 0;
  auto next = [&]() { return pos < buf.size() ? buf[pos++] : kNaN; };
  if (static_cast<std::size_t>(next()) != problems.size()) return false;
  for (const Problem& P : problems) {
    Reference r;
    r.status = static_cast<int>(next());
    r.iterations = static_cast<int>(next());
    r.tolerance = next();
    r.objective = next();
    r.t_star = next();
    r.certificate = next();
    r.x.resize(P.n);
    r.z.resize(P.m);
    for (int i = 0; i < P.n; ++i) r.x(i) = next();
    for (int i = 0; i < P.m; ++i) r.z(i) = next();
    for (int i = 0; i < P.m; ++i)
      if (next() != 0.0) r.active.push_back(i);
    out.push_back(std::move(r));
  }
  return pos == buf.size();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

TEST(QpSolverBatch, AgreesWithCvxopt) {
  const std::string python = ICUB_PYTHON3;
  const std::string script = ICUB_QP_CVXOPT_SCRIPT;
  if (python.empty()) GTEST_SKIP() << "no Python 3 interpreter was found at configure time";
  if (std::system((quoted(python) + " " + quoted(script) + " --probe").c_str()) != 0) {
    GTEST_SKIP() << python << " cannot import numpy and cvxopt (Debian: python3-numpy, "
                 << "python3-cvxopt): the cvxopt comparison is skipped";
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Problem> problems = batch_problems();
  const std::string dir = ::testing::TempDir();
  const std::string tag = std::to_string(static_cast<long>(::getpid()));  // parallel runs
  const std::string in = dir + "qp_cvxopt_problems_" + tag + ".bin";
  const std::string outp = dir + "qp_cvxopt_results_" + tag + ".bin";
  write_problems(in, problems);
  const auto t1 = std::chrono::steady_clock::now();
  const std::string cmd =
      quoted(python) + " " + quoted(script) + " " + quoted(in) + " " + quoted(outp);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<Reference> refs;
  ASSERT_TRUE(read_results(outp, problems, refs)) << "unreadable " << outp;
  if (std::getenv("ICUB_QP_KEEP_FILES") == nullptr) {  // set it to keep them for debugging
    std::remove(in.c_str());
    std::remove(outp.c_str());
  }

  // Tolerances. Objective: relative 1e-8 plus an absolute 1e-9; the objectives' terms are at most
  // ~2e5 here (|r|^2 of the contact problems), so their rounding is ~1e-10 absolute at worst and
  // the floor only matters for objectives near zero.
  constexpr double kObjRel = 1e-8;
  constexpr double kObjAbs = 1e-9;
  constexpr double kKktTol = 1e-9;   // each measure of struct Kkt
  constexpr double kWarmTol = 1e-9;  // |x_warm - x_cold|_inf / (1 + |x|_inf)

  Solvers solvers;
  int optimal = 0, infeasible = 0, ref_unknown = 0, ref_loosened = 0, ref_failed = 0, failures = 0,
      active_mismatch = 0;
  double max_obj_err = 0.0, max_obj_rel = 0.0, max_stat = 0.0, max_primal = 0.0, max_comp = 0.0,
         max_dual = 0.0, max_warm = 0.0, max_x_err = 0.0, max_exact_res = 0.0,
         max_exact_primal = 0.0, max_ref_err = 0.0, max_cert = 0.0, min_t_star = kInf,
         max_mismatch_mult = 0.0, max_mismatch_slack = 0.0;
  long iters_cold = 0, iters_warm = 0, ref_iters = 0;
  int max_iters = 0;
  auto fail = [&](std::size_t k, const std::string& what) {
    if (++failures <= 20)
      ADD_FAILURE() << "problem " << k << " (" << problems[k].kind << "): " << what;
  };
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& P = problems[k];
    const Reference& ref = refs[k];
    const Ours o = solvers.cold(P);
    const Ours w = solvers.warm(P);
    iters_cold += o.iterations;
    iters_warm += w.iterations;
    max_iters = std::max(max_iters, std::max(o.iterations, w.iterations));
    if (!o.x.allFinite() || !std::isfinite(o.objective)) fail(k, "non-finite output");
    if (w.status != o.status) {
      fail(k, std::string("warm ") + qp_status_name(w.status) + " vs cold " +
                  qp_status_name(o.status));
    }
    // cvxopt's verdict must match the construction, and ours must match cvxopt's, both ways.
    if (ref.status == 1) {
      ++infeasible;
      max_cert = std::max(max_cert, ref.certificate);
      min_t_star = std::min(min_t_star, ref.t_star);
      if (P.feasible) fail(k, "cvxopt finds a problem built feasible infeasible");
      if (o.status != QpStatus::kInfeasible) {
        fail(k, std::string("cvxopt: infeasible, ours: ") + qp_status_name(o.status));
      }
      continue;
    }
    if (ref.status == 4) {
      // cvxopt's LP finds it feasible but its qp broke down or stalled: ours must still be
      // optimal, and is checked by its KKT conditions alone (sufficient for a convex QP).
      ++ref_failed;
      if (!P.feasible) fail(k, "cvxopt's phase-1 LP finds a problem built infeasible feasible");
      const Kkt kk = kkt(P, o.x, o.lambda);
      if (o.status != QpStatus::kOptimal || kk.stationarity > kKktTol || kk.primal > kKktTol ||
          kk.dual > 0.0 || kk.complementarity > kKktTol) {
        fail(k, std::string("feasible (cvxopt LP), cvxopt qp failed, ours: ") +
                    qp_status_name(o.status));
      }
      continue;
    }
    if (!ref.solved()) {
      fail(k, "cvxopt failed (status " + std::to_string(ref.status) + ")");
      continue;
    }
    ++optimal;
    ref_iters += ref.iterations;
    if (ref.status == 3) ++ref_unknown;
    if (ref.tolerance > 1e-12) ++ref_loosened;
    if (!P.feasible) fail(k, "cvxopt solves a problem built infeasible");
    if (o.status != QpStatus::kOptimal) {
      fail(k, std::string("cvxopt solved it, ours: ") + qp_status_name(o.status));
      continue;
    }
    Eigen::VectorXd x_exact;
    double exact_res = 0.0;
    const double f_exact = exact_objective(P, ref.active, x_exact, exact_res);
    max_exact_res = std::max(max_exact_res, exact_res);
    // The exact point must itself be feasible, else cvxopt's active set was wrong.
    const Kkt ke = kkt(P, x_exact, Eigen::VectorXd::Zero(P.m));
    max_exact_primal = std::max(max_exact_primal, ke.primal);
    if (ke.primal > 1e-9 || exact_res > 1e-12) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the exact point on cvxopt's active set (%zu rows) violates a row by %.3g "
                    "(relative) or its KKT residual is %.3g",
                    ref.active.size(), ke.primal, exact_res);
      fail(k, buf);
      continue;
    }
    const double err = std::abs(o.objective - f_exact);
    max_obj_err = std::max(max_obj_err, err);
    max_obj_rel = std::max(max_obj_rel, err / std::max(std::abs(f_exact), 1e-300));
    max_ref_err =
        std::max(max_ref_err, std::abs(ref.objective - f_exact) / std::max(1.0, std::abs(f_exact)));
    if (err > kObjRel * std::abs(f_exact) + kObjAbs) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "objective %.17g, exact %.17g on cvxopt's set (cvxopt %.17g)",
                    o.objective, f_exact, ref.objective);
      fail(k, buf);
    }
    max_x_err = std::max(
        max_x_err, (o.x - x_exact).cwiseAbs().maxCoeff() / (1.0 + x_exact.cwiseAbs().maxCoeff()));
    const Kkt kk = kkt(P, o.x, o.lambda);
    max_stat = std::max(max_stat, kk.stationarity);
    max_primal = std::max(max_primal, kk.primal);
    max_dual = std::max(max_dual, kk.dual);
    max_comp = std::max(max_comp, kk.complementarity);
    if (kk.stationarity > kKktTol || kk.primal > kKktTol || kk.dual > 0.0 ||
        kk.complementarity > kKktTol) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "KKT: stationarity %.3g primal %.3g dual %.3g complementarity %.3g",
                    kk.stationarity, kk.primal, kk.dual, kk.complementarity);
      fail(k, buf);
    }
    std::vector<int> ours_sorted = o.active;
    std::sort(ours_sorted.begin(), ours_sorted.end());
    if (ours_sorted != ref.active) {
      // Degenerate or weakly active rows may differ: counted, and measured. A row only we hold
      // active must have a tiny multiplier, a row only cvxopt's set holds a tiny slack of ours.
      ++active_mismatch;
      const double l_scale =
          (o.lambda.cwiseAbs().array() * P.C.rowwise().norm().array()).maxCoeff();
      for (int i = 0; i < P.m; ++i) {
        const bool in_ours = std::binary_search(ours_sorted.begin(), ours_sorted.end(), i);
        const bool in_ref = std::binary_search(ref.active.begin(), ref.active.end(), i);
        const double norm = P.C.row(i).norm();
        if (in_ours && !in_ref) {
          max_mismatch_mult =
              std::max(max_mismatch_mult, o.lambda(i) * norm / std::max(l_scale, 1e-300));
        }
        if (in_ref && !in_ours) {
          max_mismatch_slack = std::max(max_mismatch_slack, (P.b(i) - P.C.row(i).dot(o.x)) / norm /
                                                                (1.0 + o.x.cwiseAbs().maxCoeff()));
        }
      }
    }
    const double dw = (w.x - o.x).cwiseAbs().maxCoeff() / (1.0 + o.x.cwiseAbs().maxCoeff());
    max_warm = std::max(max_warm, dw);
    if (dw > kWarmTol) fail(k, "warm start differs from cold start by " + std::to_string(dw));
  }
  const auto t3 = std::chrono::steady_clock::now();
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  std::printf(
      "[qp-cvxopt] %zu problems: %d solved by cvxopt (%d of them 'unknown' but converged, "
      "%d at a looser tolerance), %d infeasible (phase-1 t* >= %.3g, certificate residual "
      "<= %.3g), %d feasible where cvxopt's qp failed (ours checked by KKT only)\n",
      problems.size(), optimal, ref_unknown, ref_loosened, infeasible, min_t_star, max_cert,
      ref_failed);
  std::printf(
      "[qp-cvxopt] objective vs exact KKT on cvxopt's active set: max abs %.3g, max rel %.3g "
      "(cvxopt's own: max rel %.3g)\n",
      max_obj_err, max_obj_rel, max_ref_err);
  std::printf(
      "[qp-cvxopt] our KKT: stationarity %.3g, primal %.3g, dual %.3g, complementarity %.3g\n",
      max_stat, max_primal, max_dual, max_comp);
  std::printf(
      "[qp-cvxopt] x vs exact: max %.3g (rel. to 1+|x|); exact point: KKT residual %.3g, "
      "violation %.3g\n",
      max_x_err, max_exact_res, max_exact_primal);
  std::printf(
      "[qp-cvxopt] active sets differing from cvxopt's: %d (our multiplier on rows only we "
      "hold: <= %.3g of the largest; our slack on rows only cvxopt holds: <= %.3g)\n",
      active_mismatch, max_mismatch_mult, max_mismatch_slack);
  std::printf(
      "[qp-cvxopt] iterations per problem: ours cold %.2f, warm chain %.2f, max %d; cvxopt qp "
      "%.1f; "
      "warm vs cold max |dx| %.3g\n",
      static_cast<double>(iters_cold) / static_cast<double>(problems.size()),
      static_cast<double>(iters_warm) / static_cast<double>(problems.size()), max_iters,
      static_cast<double>(ref_iters) / std::max(1, optimal), max_warm);
  std::printf("[qp-cvxopt] time: generate+write %.2f s, cvxopt %.2f s, check %.2f s\n",
              secs(t0, t1), secs(t1, t2), secs(t2, t3));
  RecordProperty("problems", static_cast<int>(problems.size()));
  RecordProperty("optimal", optimal);
  RecordProperty("infeasible", infeasible);
  RecordProperty("cvxopt_failed", ref_failed);
  RecordProperty("max_objective_rel_error", std::to_string(max_obj_rel));
  RecordProperty("max_stationarity", std::to_string(max_stat));
  EXPECT_GE(problems.size(), 10000u);
  EXPECT_EQ(failures, 0);
  EXPECT_LE(ref_failed, 10);  // cvxopt's breakdowns stay rare, else the check means little
}

// ---------------------------------------------------------------------------------------------
// Warm start on a controller-like sequence.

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
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
    const testing::AllocationGuard guard;
    for (int k = 0; k < solves; ++k) {
      const Fixed& f = fixed[static_cast<std::size_t>(k) % fixed.size()];
      if (qp->solve(f.H, f.g, f.C, f.b) == QpStatus::kOptimal) ++optimal;
    }
    count = guard.count();
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(true);
#endif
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
}  // namespace icub::control
