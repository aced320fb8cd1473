#include "model/kinematics.hpp"

#include "model/detail/tree_pass.hpp"

namespace icub::model {

void forward_kinematics(const Model& model, Data& data, const ConfigVector& q) noexcept {
  detail::joint_placements(model, data, q);
  for (int b = 1; b < kNumBodies; ++b) {
    data.X_WB[b] = data.X_WB[model.parent[b]] * data.X_PB[b];
  }
  for (int k = 0; k < kNumFrames; ++k) {
    data.X_WF[k] = data.X_WB[model.frame_body[k]] * model.X_AF[k];
  }
}

void forward_kinematics(const Model& model, Data& data, const ConfigVector& q,
                        const VelocityVector& v) noexcept {
  forward_kinematics(model, data, q);
  const Mat3& R_WB = data.X_WB[0].R;
  data.v[0] = detail::base_velocity(R_WB, v);
  data.a_bias[0] = detail::base_acceleration(R_WB, data.v[0], Vec3::Zero(), Vec3::Zero());
  for (int b = 1; b < kNumBodies; ++b) {
    const int p = model.parent[b];
    const double qd = v[velocity_index(b)];
    data.v[b] = data.X_PB[b].act_inv(data.v[p]) + detail::joint_motion(qd);
    data.a_bias[b] = data.X_PB[b].act_inv(data.a_bias[p]) + detail::cross_joint(data.v[b], qd);
  }
}

}  // namespace icub::model
