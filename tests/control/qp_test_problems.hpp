// The QP tests' problem generators (the controller's contact-wrench QPs and random strictly
// convex ones, feasible or infeasible by construction) and a solve through the fixed-size solver
// of a problem's shape. Shared by qp_solver_cvxopt_test.cpp and qp_solver_warm_start_test.cpp;
// dynamic sizes on purpose (tests/ may use them), the solver under test stays fixed-size.
#pragma once

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "control/qp_solver.hpp"

namespace icub::control::qp_test {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

enum class ContactCase { kFeasible, kNearBound, kUpperBelowMin, kDemand };

// The momentum QP of one or two feet: min |A f - r|^2 + f^T W f, H = 2 (A^T A + W),
// g = -2 A^T r, with A's 6x6 block per foot [R 0; skew(p) R  R] and r around (0, 0, m g, 0...).
// Each foot has 12 rows on its wrench (f, tau) in its contact frame: friction pyramid (4),
// f_z >= f_min, f_z <= f_max (b = +inf for f_max = inf), CoP rectangle (4), torsion (2).
struct Foot {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;  // CoM to contact point
};

Problem contact_problem(int feet, const std::vector<Foot>& geometry,
                        const Eigen::Matrix<double, 6, 1>& r, double w_force, double w_moment,
                        const std::vector<double>& f_max);

// Feet under a CoM about 0.5 m above them, yawed within +-0.3 rad, tilted within +-0.05 rad.
std::vector<Foot> random_feet(Rng& rng, int feet);

// A contact problem of the given case (f_max on one foot below f_min, or an unmeetable demand
// row, are infeasible by construction).
Problem random_contact_problem(Rng& rng, int feet, ContactCase c);

// A random strictly convex QP with n variables and 2n rows of mixed scales, feasible, or with a
// Farkas-infeasible subset of rows.
Problem random_problem(Rng& rng, int n, bool infeasible);

// The >= 10,000 problems of the cvxopt check (fixed seeds), kinds interleaved.
std::vector<Problem> batch_problems();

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

}  // namespace icub::control::qp_test
