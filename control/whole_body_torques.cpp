#include "control/whole_body_torques.hpp"

#include <algorithm>
#include <cmath>

namespace icub::control {

bool WholeBodyTorques::compute(const model::MassMatrix& M, const model::VelocityVector& h,
                               const SoleJacobians& J, const SoleVector& Jdot_v,
                               const SoleVector& f_W, const SoleVector& a_des,
                               const model::JointVector& tau_posture, model::JointVector& tau,
                               const SoleRowToJoint* to_joint) noexcept {
  constexpr int nj = model::kNumJoints;
  M_llt_.compute(M);
  if (M_llt_.info() != Eigen::Success) return false;
  // M^-1 J^T; Lambda = J M^-1 B is the transpose of its joint rows (M symmetric).
  MinvJt_ = J.transpose();
  M_llt_.solveInPlace(MinvJt_);
  Lambda_ = MinvJt_.bottomRows<nj>().transpose();

  // Lambda tau = rhs makes the soles accelerate as asked, with f fixed.
  model::VelocityVector h_minus_Jtf = h;
  h_minus_Jtf.noalias() -= J.transpose() * f_W;
  SoleVector rhs = a_des - Jdot_v;
  rhs.noalias() += MinvJt_.transpose() * h_minus_Jtf;

  if (to_joint != nullptr && to_joint->weight > 0.0 && to_joint->sole >= 0 && to_joint->sole < 2) {
    // The joint's row: qddot_j = e_j^T M^-1 (B tau + J^T f - h). The sole's three linear rows
    // become P rows + u row', P = I - u u^T (an orthogonal change of the rows' basis away from
    // replacing the row along u).
    Minv_joint_.setZero();
    Minv_joint_(6 + to_joint->joint) = 1.0;
    M_llt_.solveInPlace(Minv_joint_);
    const double w = std::min(to_joint->weight, 1.0);
    const model::Vec3& u = to_joint->direction_W;
    const int r = 6 * to_joint->sole;
    const Eigen::Matrix<double, 1, nj> sole_row = u.transpose() * Lambda_.middleRows<3>(r);
    const Eigen::Matrix<double, 1, nj> joint_row = Minv_joint_.tail<nj>().transpose();
    const double n_sole = std::sqrt(sole_row.cwiseAbs2().dot(inv_weight_.transpose()));
    const double n_joint = std::sqrt(joint_row.cwiseAbs2().dot(inv_weight_.transpose()));
    if (!(n_sole > 0.0) || !(n_joint > 0.0)) return false;
    const double a_sole = (1.0 - w) / n_sole,
                 a_joint = w * (to_joint->sense < 0.0 ? -1.0 : 1.0) / n_joint;
    const Eigen::Matrix<double, 1, nj> row = a_sole * sole_row + a_joint * joint_row;
    const double row_rhs =
        a_sole * u.dot(rhs.segment<3>(r)) +
        a_joint * (to_joint->joint_acceleration_radps2 + Minv_joint_.dot(h_minus_Jtf));
    const model::Mat3 P = model::Mat3::Identity() - u * u.transpose();
    Lambda_.middleRows<3>(r) = P * Lambda_.middleRows<3>(r) + u * row;
    rhs.segment<3>(r) = P * rhs.segment<3>(r) + u * row_rhs;
  }

  // Weighted minimum: tau = tau_0 + W^-1 Lambda^T (Lambda W^-1 Lambda^T)^-1 (rhs - Lambda tau_0).
  const SoleJointMap LWinv = Lambda_ * inv_weight_.asDiagonal();
  Eigen::Matrix<double, kNumSoleRows, kNumSoleRows> LLt;
  LLt.noalias() = LWinv * Lambda_.transpose();
  LLt.diagonal().array() += damping_ * LLt.trace() / kNumSoleRows;
  LLt_llt_.compute(LLt);
  if (LLt_llt_.info() != Eigen::Success) return false;
  SoleVector y = rhs;
  y.noalias() -= Lambda_ * tau_posture;
  LLt_llt_.solveInPlace(y);
  model::JointVector result = tau_posture;
  result.noalias() += LWinv.transpose() * y;
  if (!result.allFinite()) return false;
  tau = result;
  return true;
}

}  // namespace icub::control
