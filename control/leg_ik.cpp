#include "control/leg_ik.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include <Eigen/Cholesky>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"

namespace icub::control {
namespace {

using model::Mat3;
using model::Se3;
using model::Vec3;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr std::array<std::array<std::string_view, kLegJoints>, 2> kLegJointNames = {{
    {"l_hip_pitch", "l_hip_roll", "l_hip_yaw", "l_knee", "l_ankle_pitch", "l_ankle_roll"},
    {"r_hip_pitch", "r_hip_roll", "r_hip_yaw", "r_knee", "r_ankle_pitch", "r_ankle_roll"},
}};

// A joint closer than this to a limit counts as at it (rad): clamping puts it there exactly.
constexpr double kAtLimit_rad = 1e-9;
constexpr int kKnee = 3;  // in LegJointVector
// The knee retry's start: bent forward this much (rad), clearly on the bent-knee branch.
constexpr double kKneeRetryBend_rad = 0.3;

bool finite(const Se3& X) noexcept { return X.R.allFinite() && X.p.allFinite(); }

// Finite, orthonormal to 1e-6 and proper: what FK and normalised quaternions give.
bool valid_pose(const Se3& X) noexcept {
  if (!finite(X)) return false;
  const Mat3 E = X.R.transpose() * X.R - Mat3::Identity();
  return E.cwiseAbs().maxCoeff() <= 1e-6 && X.R.determinant() > 0.0;
}

// X_PJ * Rz(q): one sine, one cosine and two column blends, as model/detail/tree_pass.hpp.
Se3 joint_placement(const Se3& X_PJ, double q) noexcept {
  const double c = std::cos(q);
  const double s = std::sin(q);
  Se3 X;
  X.R.col(0) = c * X_PJ.R.col(0) + s * X_PJ.R.col(1);
  X.R.col(1) = c * X_PJ.R.col(1) - s * X_PJ.R.col(0);
  X.R.col(2) = X_PJ.R.col(2);
  X.p = X_PJ.p;
  return X;
}

// The rotation vector w with R = exp(w), |w| <= pi, through the unit quaternion (robust near pi).
Vec3 log3(const Mat3& R) noexcept {
  Eigen::Quaterniond quat(R);
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  const Vec3 v = quat.vec();
  const double s = v.norm();
  // angle = 2 atan2(s, w); angle / s -> 2 / w as s -> 0.
  const double k = s > 1e-12 ? 2.0 * std::atan2(s, quat.w()) / s : 2.0 / quat.w();
  return k * v;
}

}  // namespace

LegIk::LegIk(const model::Model& model, const LegIkConfig& config) noexcept
    : model_(&model), config_(config) {
  config_.max_iterations = std::max(config_.max_iterations, 1);
  config_.com_max_iterations = std::max(config_.com_max_iterations, 1);
  const int root_frame = model::index(model::Frame::kRoot);
  valid_ = model.frame_body[root_frame] == 0;
  X_RootBody0_ = model.X_AF[root_frame].inverse();
  for (int leg = 0; leg < 2; ++leg) {
    Chain& chain = chain_[leg];
    int parent = 0;
    for (int k = 0; k < kLegJoints; ++k) {
      const int j = model::joint_index(kLegJointNames[leg][k]);
      joints_[leg][k] = j < 0 ? 0 : j;
      if (j < 0) {
        valid_ = false;
        continue;
      }
      const int body = model::body_of_joint(j);
      valid_ = valid_ && model.parent[body] == parent;
      parent = body;
      chain.X_PJ[k] = model.X_PJ[body];
      chain.lower[k] = model.q_lower_rad[j];
      chain.upper[k] = model.q_upper_rad[j];
    }
    const int sole = model::index(model::sole_frame(static_cast<model::Foot>(leg)));
    valid_ = valid_ && model.frame_body[sole] == parent;
    chain.X_AF = model.X_AF[sole];
  }
}

LegJointVector LegIk::leg_values(model::Foot leg, const model::JointVector& q) const noexcept {
  LegJointVector q_leg;
  for (int k = 0; k < kLegJoints; ++k) q_leg[k] = q[joints_[static_cast<int>(leg)][k]];
  return q_leg;
}

Se3 LegIk::sole_in_root(model::Foot leg, const LegJointVector& q_leg) const noexcept {
  const Chain& chain = chain_[static_cast<int>(leg)];
  Se3 X = X_RootBody0_;
  for (int k = 0; k < kLegJoints; ++k) X = X * joint_placement(chain.X_PJ[k], q_leg[k]);
  return X * chain.X_AF;
}

LegIkResult LegIk::solve_leg(model::Foot leg, const Se3& X_WRoot, const Se3& X_WSole,
                             LegJointVector& q_leg) const noexcept {
  if (!valid_ || !valid_pose(X_WRoot) || !valid_pose(X_WSole) || !q_leg.allFinite()) {
    return {};  // kInvalidInput
  }
  const Chain& chain = chain_[static_cast<int>(leg)];
  // The target in the root body's frame, where the chain is evaluated.
  const Se3 X_B0Target = (X_WRoot * X_RootBody0_).inverse() * X_WSole;
  LegJointVector q = q_leg.cwiseMax(chain.lower).cwiseMin(chain.upper);
  double error = 0.0;
  LegIkResult result = newton(chain, X_B0Target, q, error);

  // The knee bends one way only (iCub's stops: -124 .. +4 deg). Started on the straight or
  // hyperextended side, Newton can shorten the leg by pushing the knee backwards, towards or into
  // its stop: a local minimum of the constrained problem, on the mirror branch. Once, when it
  // ends there unconverged: retry from the stuck joints with the knee bent forward, and keep the
  // better of the two.
  if (!result.converged() && q[kKnee] >= 0.0 && chain.upper[kKnee] > 0.0) {
    LegJointVector q_retry = q;
    q_retry[kKnee] = std::max(-kKneeRetryBend_rad, chain.lower[kKnee]);
    double error_retry = 0.0;
    LegIkResult retry = newton(chain, X_B0Target, q_retry, error_retry);
    retry.iterations += result.iterations;
    if (retry.converged() || error_retry < error) {
      result = retry;
      q = q_retry;
    } else {
      result.iterations = retry.iterations;
    }
  }
  q_leg = q;
  return result;
}

LegIkResult LegIk::newton(const Chain& chain, const Se3& X_B0Target, LegJointVector& q,
                          double& weighted_error) const noexcept {
  LegIkResult result;
  const double w2 = config_.orientation_weight_m * config_.orientation_weight_m;
  double previous_error = 0.0;
  int stalled = 0;
  result.status = LegIkStatus::kIterationLimit;
  for (int it = 0;; ++it) {
    // The chain: joint axes z_k and origins p_k (root body frame), then the sole.
    std::array<Vec3, kLegJoints> z, p;
    Se3 X;
    for (int k = 0; k < kLegJoints; ++k) {
      X = X * joint_placement(chain.X_PJ[k], q[k]);
      z[k] = X.R.col(2);
      p[k] = X.p;
    }
    X = X * chain.X_AF;

    const Vec3 e_p = X_B0Target.p - X.p;
    const Vec3 e_o = log3(X_B0Target.R * X.R.transpose());
    const double error = std::sqrt(e_p.squaredNorm() + w2 * e_o.squaredNorm());
    result.iterations = it;
    result.position_error_m = e_p.norm();
    result.orientation_error_rad = e_o.norm();
    weighted_error = error;
    if (result.position_error_m <= config_.position_tolerance_m &&
        result.orientation_error_rad <= config_.orientation_tolerance_rad) {
      result.status = LegIkStatus::kConverged;
      break;
    }
    // Stall: two iterations in a row with less than stall_ratio of improvement.
    if (it > 0) {
      stalled = (previous_error - error < config_.stall_ratio * previous_error) ? stalled + 1 : 0;
      if (stalled >= 2) {
        result.status = LegIkStatus::kUnreachable;
        break;
      }
    }
    previous_error = error;
    if (it == config_.max_iterations) break;

    // Jacobian of (p_sole, orientation), root body frame: columns (z_k x (p - p_k), z_k).
    Mat6 J;
    for (int k = 0; k < kLegJoints; ++k) {
      J.col(k) << z[k].cross(X.p - p[k]), z[k];
    }
    // Normal equations of the weighted, damped least squares.
    Mat6 JtW = J.transpose();
    JtW.rightCols<3>() *= w2;
    const Mat6 H0 = JtW * J;
    const Vec6 g0 = JtW.leftCols<3>() * e_p + JtW.rightCols<3>() * e_o;
    const double lambda = 0.5 * error * error + config_.damping_bias;

    // Freeze joints at a limit whose step points outward, until no new one appears.
    std::uint32_t frozen = 0;
    LegJointVector dq;
    for (int round = 0; round <= kLegJoints; ++round) {
      Mat6 H = H0;
      Vec6 g = g0;
      for (int k = 0; k < kLegJoints; ++k) {
        if (frozen & (1u << k)) {
          H.row(k).setZero();
          H.col(k).setZero();
          g[k] = 0.0;
        }
      }
      H.diagonal().array() += lambda;
      dq = H.llt().solve(g);
      std::uint32_t newly = 0;
      for (int k = 0; k < kLegJoints; ++k) {
        if (frozen & (1u << k)) continue;
        if ((q[k] <= chain.lower[k] + kAtLimit_rad && dq[k] < 0.0) ||
            (q[k] >= chain.upper[k] - kAtLimit_rad && dq[k] > 0.0)) {
          newly |= 1u << k;
        }
      }
      if (newly == 0) break;
      frozen |= newly;
    }
    // Bounded step, then the projection onto the limits.
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > config_.max_step_rad) dq *= config_.max_step_rad / largest;
    q = (q + dq).cwiseMax(chain.lower).cwiseMin(chain.upper);
  }

  for (int k = 0; k < kLegJoints; ++k) {
    if (q[k] <= chain.lower[k] + kAtLimit_rad || q[k] >= chain.upper[k] - kAtLimit_rad) {
      result.limited_joints |= 1u << k;
    }
  }
  return result;
}

LegsIkResult LegIk::solve_legs(const Se3& X_WRoot, const Se3& X_WLeftSole, const Se3& X_WRightSole,
                               const model::JointVector& q_current,
                               model::JointVector& q_ref) const noexcept {
  LegsIkResult result;
  if (!valid_ || !valid_pose(X_WRoot) || !q_current.allFinite()) return result;  // kInvalidInput
  const model::JointVector q_in = q_current;  // q_ref may alias q_current
  q_ref = q_in;
  const std::array<const Se3*, 2> soles = {&X_WLeftSole, &X_WRightSole};
  for (int leg = 0; leg < 2; ++leg) {
    const auto foot = static_cast<model::Foot>(leg);
    LegJointVector q_leg = leg_values(foot, q_in);
    result.leg[leg] = solve_leg(foot, X_WRoot, *soles[leg], q_leg);
    if (result.leg[leg].status == LegIkStatus::kInvalidInput) continue;
    for (int k = 0; k < kLegJoints; ++k) q_ref[joints_[leg][k]] = q_leg[k];
  }
  return result;
}

BaseForComResult LegIk::solve_base_for_com(const Vec3& p_WCom_desired, const Se3& X_WRoot_guess,
                                           const Se3& X_WLeftSole, const Se3& X_WRightSole,
                                           const model::JointVector& q_current,
                                           model::JointVector& q_ref) noexcept {
  BaseForComResult result;
  result.X_WRoot = X_WRoot_guess;
  if (!valid_ || !p_WCom_desired.allFinite() || !valid_pose(X_WRoot_guess) ||
      !valid_pose(X_WLeftSole) || !valid_pose(X_WRightSole) || !q_current.allFinite()) {
    return result;
  }
  result.valid = true;

  // The configuration for the model's FK: the root body's pose and the joints.
  model::ConfigVector q = model::neutral_configuration();
  Se3 X_WRoot = X_WRoot_guess;
  Eigen::Quaterniond quat(Mat3(X_WRoot.R * X_RootBody0_.R));
  quat.normalize();
  q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();

  model::JointVector q_joints = q_current;  // each leg solve starts from the previous solution
  for (int it = 1;; ++it) {
    result.legs = solve_legs(X_WRoot, X_WLeftSole, X_WRightSole, q_joints, q_joints);
    q.head<3>() = X_WRoot.act(X_RootBody0_.p);
    q.tail<model::kNumJoints>() = q_joints;
    model::forward_kinematics(*model_, data_, q);
    model::center_of_mass(*model_, data_);
    result.iterations = it;
    result.p_WCom = data_.p_WCom;
    result.com_residual_W = p_WCom_desired - data_.p_WCom;
    if (result.com_residual_W.norm() <= config_.com_tolerance_m) break;
    if (it == config_.com_max_iterations) break;
    X_WRoot.p += config_.com_gain * result.com_residual_W;
  }
  result.X_WRoot = X_WRoot;
  result.converged =
      result.com_residual_W.norm() <= config_.com_tolerance_m && result.legs.converged();
  q_ref = q_joints;
  return result;
}

}  // namespace icub::control
