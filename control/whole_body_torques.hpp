// Joint torques from the constrained free-floating dynamics (paper eq. 6; Nava et al. 2016):
//   M(q) vdot + h(q, v) = B tau + J^T f,   J vdot + Jdot v = a_des,
// with f the contact wrenches of the QP (eq. 5), fixed: this is the hierarchy, the momentum task
// first. Among the torques that satisfy both, the one closest to the postural torques tau_0 in the
// metric W (diagonal > 0):
//   tau = tau_0 + W^-1 Lambda^T (Lambda W^-1 Lambda^T)^-1 (rhs - Lambda tau_0),
//   Lambda = J M^-1 B (12 x 23),  rhs = a_des - Jdot v + J M^-1 (h - J^T f),
// i.e. tau_0 projected on the null space of Lambda (the postural task, eq. 6d) plus the torques
// that make the soles accelerate as asked.
// J stacks the two sole frames (left, right; 6 rows each, mixed, world-aligned). A sole in contact
// has a_des = 0 (the contact constraint, plus feedback); a swinging sole has the acceleration of
// its motion task, so the sizes do not change at a contact switch and the torques stay continuous
// when the foot's wrench has ramped to zero and its task starts from the current pose.
#pragma once

#include <Eigen/Cholesky>

#include "model/model.hpp"

namespace icub::control {

inline constexpr int kNumSoleRows = 12;
using SoleJacobians = Eigen::Matrix<double, kNumSoleRows, model::kNv>;
using SoleVector = Eigen::Matrix<double, kNumSoleRows, 1>;
using SoleJointMap = Eigen::Matrix<double, kNumSoleRows, model::kNumJoints>;

// One direction of a swinging sole's linear task handed to a joint's acceleration: near a
// straight knee the leg's length along the hip-ankle line is the Jacobian's singular direction,
// where any demand (the base moving off, the lift) becomes an unbounded knee acceleration whose
// sign the knee's side of straight decides (docs/decisions.md). The sole's row along direction_W
// becomes (1 - weight) of itself plus weight x sense x the joint's row, both rows scaled to unit
// norm in the metric W^-1 first (so the weight shares the row evenly), asking qddot_joint =
// joint_acceleration_radps2; the other five rows stay. weight 0: unchanged.
struct SoleRowToJoint {
  int sole = -1;  // 0 left, 1 right (the rows 6 sole ..); < 0: none
  model::Vec3 direction_W = model::Vec3::UnitZ();  // unit, world
  int joint = 0;                                   // model::kJointNames index
  double weight = 0.0;                             // in [0, 1]
  double joint_acceleration_radps2 = 0.0;
  // +1 or -1: the sign of the sole's motion along direction_W per joint radian (far from the
  // singularity), so that the two rows' demands agree.
  double sense = 1.0;
};

class WholeBodyTorques {
 public:
  // weight: W's diagonal (23, > 0); damping: relative damping of Lambda W^-1 Lambda^T
  // (dimensionless, times its mean diagonal), which keeps the result bounded at a leg singularity
  // (straight knee). Small: the matrix is badly conditioned (light feet, heavy base), and 1e-8
  // already costs 1e-3 m/s^2 of sole acceleration.
  explicit WholeBodyTorques(const model::JointVector& weight = model::JointVector::Ones(),
                            double damping = 1e-12) noexcept
      : inv_weight_(weight.cwiseInverse()), damping_(damping) {}

  // M: mass matrix (kNv x kNv, mixed); h: C(q, v) v + g(q) (kNv);
  // J: sole Jacobians (12 x kNv); Jdot_v: (12) sole classical accelerations at zero vdot;
  // f_W: sole wrenches (12; force N and moment N m about each sole origin, world axes), applied on
  // the robot; a_des: desired sole accelerations (12; linear m/s^2, angular rad/s^2, world);
  // tau_posture: postural torques tau_0 (23, N m); to_joint: a sole direction handed to a joint
  // (nullptr or weight 0: none). Writes tau (23, N m), unsaturated. Returns false (and tau
  // unchanged) when a factorisation fails or the result is not finite.
  [[nodiscard]] bool compute(const model::MassMatrix& M, const model::VelocityVector& h,
                             const SoleJacobians& J, const SoleVector& Jdot_v,
                             const SoleVector& f_W, const SoleVector& a_des,
                             const model::JointVector& tau_posture, model::JointVector& tau,
                             const SoleRowToJoint* to_joint = nullptr) noexcept;

  // Lambda (12 x 23) of the last compute() (with a sole row handed to a joint: as changed).
  const SoleJointMap& lambda() const noexcept { return Lambda_; }

 private:
  model::JointVector inv_weight_;
  double damping_;
  Eigen::LLT<model::MassMatrix> M_llt_;
  Eigen::Matrix<double, model::kNv, kNumSoleRows> MinvJt_;
  model::VelocityVector Minv_joint_;
  SoleJointMap Lambda_;
  Eigen::LLT<Eigen::Matrix<double, kNumSoleRows, kNumSoleRows>> LLt_llt_;
};

}  // namespace icub::control
