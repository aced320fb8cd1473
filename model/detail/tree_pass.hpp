// Shared inner passes of the algorithms: joint placements and body velocities.
#pragma once

#include <cmath>

#include "model/data.hpp"

namespace icub::model::detail {

// R_WB of the base from q (quaternion x, y, z, w at q[3..6]).
inline Mat3 base_rotation(const ConfigVector& q) noexcept {
  return Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix();
}

// X_PB of every body and X_WB of the root. The joint rotates about z of its A frame, so
// X_PB = X_PJ * Rz(q) costs one sine and cosine and two column blends.
inline void joint_placements(const Model& model, Data& data, const ConfigVector& q) noexcept {
  data.X_WB[0] = {base_rotation(q), q.head<3>()};
  data.X_PB[0] = data.X_WB[0];
  for (int b = 1; b < kNumBodies; ++b) {
    const double qj = q[6 + b];
    const double c = std::cos(qj);
    const double s = std::sin(qj);
    const Se3& T = model.X_PJ[b];
    Se3& X = data.X_PB[b];
    X.R.col(0) = c * T.R.col(0) + s * T.R.col(1);
    X.R.col(1) = c * T.R.col(1) - s * T.R.col(0);
    X.R.col(2) = T.R.col(2);
    X.p = T.p;
  }
}

// Root velocity in root coordinates from the mixed velocity: (R^T pdot, R^T omega).
inline Motion base_velocity(const Mat3& R_WB, const VelocityVector& v) noexcept {
  return {R_WB.transpose() * v.head<3>(), R_WB.transpose() * v.segment<3>(3)};
}

// Root acceleration in root coordinates from the mixed acceleration: d/dt (R^T pdot) adds
// -omega_B x v_B to R^T pddot.
inline Motion base_acceleration(const Mat3& R_WB, const Motion& v_B, const Vec3& pddot_W,
                                const Vec3& omegadot_W) noexcept {
  return {R_WB.transpose() * pddot_W - v_B.w.cross(v_B.v), R_WB.transpose() * omegadot_W};
}

// Joint motion S qd along z.
inline Motion joint_motion(double qd) noexcept { return {Vec3::Zero(), Vec3(0.0, 0.0, qd)}; }

// v x (S qd) for S along z.
inline Motion cross_joint(const Motion& v, double qd) noexcept {
  return {Vec3(v.v.y() * qd, -v.v.x() * qd, 0.0), Vec3(v.w.y() * qd, -v.w.x() * qd, 0.0)};
}

}  // namespace icub::model::detail
