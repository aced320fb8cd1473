// The simulator's own test controller: a PD posture hold with contact-consistent gravity
// compensation for a robot standing on both feet. Not the product's controller (control/): it
// exists so the plant can be exercised and checked on its own (standing, drops, sensors).
//
// Gravity compensation: the weight is shared by the two sole wrenches f (12) with the minimum-norm
// solution of the root rows of g(q) = J_c^T f, and the joints supply tau = g_j(q) - J_cj^T f.
#pragma once

#include "model/data.hpp"

namespace icub::sim {

struct PostureHoldGains {
  double kp_Nmprad = 100.0;
  double kd_Nmsprad = 2.0;
};

class PostureHold {
 public:
  PostureHold(const model::Model& model, const model::JointVector& q_ref,
              PostureHoldGains gains = {});

  // Joint torques for the measured (q, v), N m.
  const model::JointVector& update(const model::ConfigVector& q,
                                   const model::VelocityVector& v) noexcept;

  // The two sole wrenches (left, right; world axes, at the sole origins) of the last update.
  const Eigen::Matrix<double, 12, 1>& sole_wrenches() const noexcept { return f_; }
  const model::JointVector& gravity_torques() const noexcept { return tau_g_; }
  const model::JointVector& reference() const noexcept { return q_ref_; }
  const PostureHoldGains& gains() const noexcept { return gains_; }

 private:
  const model::Model& model_;
  model::Data data_;
  model::JointVector q_ref_;
  PostureHoldGains gains_;
  model::JointVector tau_g_ = model::JointVector::Zero();
  model::JointVector tau_ = model::JointVector::Zero();
  Eigen::Matrix<double, 12, 1> f_ = Eigen::Matrix<double, 12, 1>::Zero();
};

}  // namespace icub::sim
