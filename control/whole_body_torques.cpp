#include "control/whole_body_torques.hpp"

namespace icub::control {

bool WholeBodyTorques::compute(const model::MassMatrix& M, const model::VelocityVector& h,
                               const SoleJacobians& J, const SoleVector& Jdot_v,
                               const SoleVector& f_W, const SoleVector& a_des,
                               const model::JointVector& tau_posture,
                               model::JointVector& tau) noexcept {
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
