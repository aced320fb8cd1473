// The QP tests' problem generators: see qp_test_problems.hpp.
#include "tests/control/qp_test_problems.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include <Eigen/Geometry>

namespace icub::control::qp_test {
namespace {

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

}  // namespace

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

}  // namespace icub::control::qp_test
