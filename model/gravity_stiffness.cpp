#include "model/gravity_stiffness.hpp"

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"

namespace icub::model {
namespace {

// The CoM's world height with the joints at qj and the base placed so that `fixed` is at X_WF.
double com_height(const Model& model, Data& data, const Se3& X_WF, const JointVector& qj,
                  Frame fixed) noexcept {
  ConfigVector q = neutral_configuration();
  q.tail<kNumJoints>() = qj;
  forward_kinematics(model, data, q);
  center_of_mass(model, data);
  const Se3& X_BF = frame_pose(data, fixed);
  // X_WB = X_WF X_BF^-1; only z of X_WB p_BCom is needed.
  const Mat3 R_WB = X_WF.R * X_BF.R.transpose();
  const Vec3 p_WB = X_WF.p - R_WB * X_BF.p;
  return (p_WB + R_WB * data.p_WCom).z();
}

}  // namespace

void gravity_stiffness(const Model& model, Data& data, const ConfigVector& q, Frame fixed,
                       JointMatrix& G) noexcept {
  forward_kinematics(model, data, q);
  center_of_mass(model, data);
  const Se3 X_WF = frame_pose(data, fixed);
  const double mg = data.mass_kg * -model.gravity_W.z();
  const JointVector q0 = q.tail<kNumJoints>();
  constexpr double h = 1e-4;
  const double z0 = com_height(model, data, X_WF, q0, fixed);
  for (int i = 0; i < kNumJoints; ++i) {
    for (int j = i; j < kNumJoints; ++j) {
      double d2;
      if (i == j) {
        JointVector qp = q0, qm = q0;
        qp[i] += h;
        qm[i] -= h;
        d2 = (com_height(model, data, X_WF, qp, fixed) - 2.0 * z0 +
              com_height(model, data, X_WF, qm, fixed)) /
             (h * h);
      } else {
        JointVector a = q0, b = q0, c = q0, d = q0;
        a[i] += h, a[j] += h;
        b[i] += h, b[j] -= h;
        c[i] -= h, c[j] += h;
        d[i] -= h, d[j] -= h;
        d2 = (com_height(model, data, X_WF, a, fixed) - com_height(model, data, X_WF, b, fixed) -
              com_height(model, data, X_WF, c, fixed) + com_height(model, data, X_WF, d, fixed)) /
             (4.0 * h * h);
      }
      G(i, j) = G(j, i) = -mg * d2;
    }
  }
}

}  // namespace icub::model
