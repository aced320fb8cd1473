#include "sim/posture_hold.hpp"

#include <Eigen/Cholesky>

#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"

namespace icub::sim {

PostureHold::PostureHold(const model::Model& model, const model::JointVector& q_ref,
                         PostureHoldGains gains)
    : model_(model), q_ref_(q_ref), gains_(gains) {}

const model::JointVector& PostureHold::update(const model::ConfigVector& q,
                                              const model::VelocityVector& v) noexcept {
  const model::VelocityVector& g =
      model::nonlinear_effects(model_, data_, q, model::VelocityVector::Zero());
  model::forward_kinematics(model_, data_, q);
  Eigen::Matrix<double, 12, model::kNv> J_c;
  model::FrameJacobian J;
  model::frame_jacobian(model_, data_, model::Frame::kLeftSole, J);
  J_c.topRows<6>() = J;
  model::frame_jacobian(model_, data_, model::Frame::kRightSole, J);
  J_c.bottomRows<6>() = J;

  // Minimum-norm wrenches holding the root: A f = g_root with A = J_c,root^T (6 x 12).
  const Eigen::Matrix<double, 6, 12> A = J_c.leftCols<6>().transpose();
  const Eigen::Matrix<double, 6, 6> AAt = A * A.transpose();
  f_ = A.transpose() * AAt.llt().solve(g.head<6>());
  tau_g_ = g.tail<model::kNumJoints>() - J_c.rightCols<model::kNumJoints>().transpose() * f_;

  tau_ = tau_g_ + gains_.kp_Nmprad * (q_ref_ - q.tail<model::kNumJoints>()) -
         gains_.kd_Nmsprad * v.tail<model::kNumJoints>();
  return tau_;
}

}  // namespace icub::sim
