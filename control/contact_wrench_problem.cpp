#include "control/contact_wrench_problem.hpp"

#include <algorithm>
#include <cmath>

namespace icub::control {

void foot_wrench_constraints(const ContactParameters& params, model::Foot foot, double f_min_N,
                             double f_max_N, Eigen::Matrix<double, 12, 6>& C,
                             Eigen::Matrix<double, 12, 1>& b) noexcept {
  const double mu = params.friction_coefficient;
  const double mu_t = params.torsional_coefficient;
  const model::FootRectangle r = model::for_foot(params.cop_rectangle, foot);
  // w = (fx, fy, fz, tx, ty, tz); every row is homogeneous in w except the normal-force bounds.
  C.setZero();
  b.setZero();
  C.row(0) << 1, 0, -mu, 0, 0, 0;   //  fx <= mu fz
  C.row(1) << -1, 0, -mu, 0, 0, 0;  // -fx <= mu fz
  C.row(2) << 0, 1, -mu, 0, 0, 0;
  C.row(3) << 0, -1, -mu, 0, 0, 0;
  C.row(4) << 0, 0, -1, 0, 0, 0;  // fz >= f_min
  b(4) = -f_min_N;
  C.row(5) << 0, 0, 1, 0, 0, 0;  // fz <= f_max
  b(5) = f_max_N;
  // CoP x = -ty / fz in [x_min, x_max], y = tx / fz in [y_min, y_max].
  C.row(6) << 0, 0, -r.x_max, 0, -1, 0;
  C.row(7) << 0, 0, r.x_min, 0, 1, 0;
  C.row(8) << 0, 0, -r.y_max, 1, 0, 0;
  C.row(9) << 0, 0, r.y_min, -1, 0, 0;
  C.row(10) << 0, 0, -mu_t, 0, 0, 1;
  C.row(11) << 0, 0, -mu_t, 0, 0, -1;
}

model::Mat6 foot_momentum_map(const model::Mat3& R_WC, const model::Vec3& p_WC,
                              const model::Vec3& p_WCom) noexcept {
  model::Mat6 A;
  A.topLeftCorner<3, 3>() = R_WC;
  A.topRightCorner<3, 3>().setZero();
  A.bottomLeftCorner<3, 3>() = model::skew(p_WC - p_WCom) * R_WC;
  A.bottomRightCorner<3, 3>() = R_WC;
  return A;
}

ContactWrenchProblem::ContactWrenchProblem(const ContactParameters& params) noexcept
    : params_(params) {}

void ContactWrenchProblem::reset_warm_start() noexcept {
  single_.reset_warm_start();
  double_.reset_warm_start();
}

namespace {

// Objective terms of |A w - r|^2_Wh + (w - w_ref)^T W_reg (w - w_ref) as 1/2 w^T H w + g^T w.
template <int N>
void least_squares_terms(const Eigen::Matrix<double, 6, N>& A, const model::Vec6& r,
                         const Eigen::Matrix<double, N, 1>& w_ref, const ContactParameters& p,
                         Eigen::Matrix<double, N, N>& H, Eigen::Matrix<double, N, 1>& g) noexcept {
  model::Vec6 wh;
  wh << p.weight_linear, p.weight_linear, p.weight_linear, p.weight_angular, p.weight_angular,
      p.weight_angular;
  const Eigen::Matrix<double, N, 6> AtW = A.transpose() * wh.asDiagonal();
  H.noalias() = 2.0 * AtW * A;
  g.noalias() = -2.0 * AtW * r;
  for (int k = 0; k < N; ++k) {
    const double weight = (k % 6) < 3 ? p.regularisation_force : p.regularisation_moment;
    H(k, k) += 2.0 * weight;
    g(k) -= 2.0 * weight * w_ref(k);
  }
}

Eigen::Vector2d cop_of(const Wrench& w) noexcept {
  if (!(w(2) > 1e-9)) return Eigen::Vector2d::Zero();
  return {-w(4) / w(2), w(3) / w(2)};
}

}  // namespace

const ContactWrenchSolution& ContactWrenchProblem::solve(const std::array<FootContact, 2>& feet,
                                                         const model::Vec6& hdot_desired_W,
                                                         double mass_kg,
                                                         const model::Vec3& gravity_W,
                                                         const model::Vec3& p_WCom) noexcept {
  ContactWrenchSolution& s = solution_;
  s.w_C[0].setZero();
  s.w_C[1].setZero();
  // Target of A w: the desired rate minus gravity's contribution.
  model::Vec6 r = hdot_desired_W;
  r.head<3>() -= mass_kg * gravity_W;

  const int num_active = (feet[0].active ? 1 : 0) + (feet[1].active ? 1 : 0);
  if (num_active == 0) {
    s.status = QpStatus::kInvalidInput;
    s.iterations = 0;
  } else if (num_active == 1) {
    const int i = feet[0].active ? 0 : 1;
    const model::Mat6 A = foot_momentum_map(feet[i].R_WC, feet[i].p_WC, p_WCom);
    Eigen::Matrix<double, 6, 6> H;
    Eigen::Matrix<double, 6, 1> g;
    Eigen::Matrix<double, 6, 1> w_ref = Eigen::Matrix<double, 6, 1>::Zero();
    w_ref(2) = -mass_kg * gravity_W.z();
    s.reference_normal_force_N = {i == 0 ? w_ref(2) : 0.0, i == 1 ? w_ref(2) : 0.0};
    least_squares_terms<6>(A, r, w_ref, params_, H, g);
    Eigen::Matrix<double, 12, 6> C;
    Eigen::Matrix<double, 12, 1> b;
    foot_wrench_constraints(params_, static_cast<model::Foot>(i), feet[i].f_min_N, feet[i].f_max_N,
                            C, b);
    s.status = single_.solve(H, g, C, b);
    s.iterations = single_.iterations();
    s.w_C[i] = single_.x();
  } else {
    Eigen::Matrix<double, 6, 12> A;
    A.leftCols<6>() = foot_momentum_map(feet[0].R_WC, feet[0].p_WC, p_WCom);
    A.rightCols<6>() = foot_momentum_map(feet[1].R_WC, feet[1].p_WC, p_WCom);
    Eigen::Matrix<double, 12, 12> H;
    Eigen::Matrix<double, 12, 1> g;
    // The weight shared by the CoM's place between the control rectangles' centres.
    const auto centre = [&](model::Foot foot) {
      const model::FootRectangle rect = model::for_foot(params_.cop_rectangle, foot);
      return model::Vec3(0.5 * (rect.x_min + rect.x_max), 0.5 * (rect.y_min + rect.y_max), 0.0);
    };
    const model::Vec3 c_L = feet[0].p_WC + feet[0].R_WC * centre(model::Foot::kLeft);
    const model::Vec3 c_R = feet[1].p_WC + feet[1].R_WC * centre(model::Foot::kRight);
    model::Vec3 d = c_L - c_R;
    d.z() = 0.0;
    model::Vec3 e = p_WCom - c_R;
    e.z() = 0.0;
    const double d2 = d.squaredNorm();
    const double share_left = d2 > 1e-12 ? std::clamp(e.dot(d) / d2, 0.0, 1.0) : 0.5;
    const double weight_N = -mass_kg * gravity_W.z();
    Eigen::Matrix<double, 12, 1> w_ref = Eigen::Matrix<double, 12, 1>::Zero();
    w_ref(2) = share_left * weight_N;
    w_ref(8) = (1.0 - share_left) * weight_N;
    s.reference_normal_force_N = {w_ref(2), w_ref(8)};
    least_squares_terms<12>(A, r, w_ref, params_, H, g);
    Eigen::Matrix<double, 24, 12> C = Eigen::Matrix<double, 24, 12>::Zero();
    Eigen::Matrix<double, 24, 1> b;
    Eigen::Matrix<double, 12, 6> Ci;
    Eigen::Matrix<double, 12, 1> bi;
    for (int i = 0; i < 2; ++i) {
      foot_wrench_constraints(params_, static_cast<model::Foot>(i), feet[i].f_min_N,
                              feet[i].f_max_N, Ci, bi);
      C.block<12, 6>(12 * i, 6 * i) = Ci;
      b.segment<12>(12 * i) = bi;
    }
    s.status = double_.solve(H, g, C, b);
    s.iterations = double_.iterations();
    s.w_C[0] = double_.x().head<6>();
    s.w_C[1] = double_.x().tail<6>();
  }

  s.hdot_W.setZero();
  s.hdot_W.head<3>() = mass_kg * gravity_W;
  for (int i = 0; i < 2; ++i) {
    s.cop_C[i] = cop_of(s.w_C[i]);
    if (feet[i].active)
      s.hdot_W += foot_momentum_map(feet[i].R_WC, feet[i].p_WC, p_WCom) * s.w_C[i];
  }
  return s;
}

}  // namespace icub::control
