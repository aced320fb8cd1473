#include "model/rnea.hpp"

#include "model/detail/tree_pass.hpp"

namespace icub::model {

const VelocityVector& rnea(const Model& model, Data& data, const ConfigVector& q,
                           const VelocityVector& v, const VelocityVector& vdot) noexcept {
  detail::joint_placements(model, data, q);
  const Mat3& R = data.X_WB[0].R;

  // Gravity enters as an upward acceleration of the root: a_0 - (R^T g, 0).
  data.v[0] = detail::base_velocity(R, v);
  data.a[0] = detail::base_acceleration(R, data.v[0], vdot.head<3>(), vdot.segment<3>(3));
  data.a[0].v -= R.transpose() * model.gravity_W;
  {
    const Inertia& I = model.inertia[0];
    data.f[0] = I * data.a[0] + cross(data.v[0], I * data.v[0]);
  }

  for (int b = 1; b < kNumBodies; ++b) {
    const int p = model.parent[b];
    const int i = velocity_index(b);
    const Se3& X = data.X_PB[b];
    const double qd = v[i];
    data.v[b] = X.act_inv(data.v[p]) + detail::joint_motion(qd);
    data.a[b] = X.act_inv(data.a[p]) + detail::cross_joint(data.v[b], qd);
    data.a[b].w.z() += vdot[i];
    const Inertia& I = model.inertia[b];
    data.f[b] = I * data.a[b] + cross(data.v[b], I * data.v[b]);
  }

  for (int b = kNumBodies - 1; b > 0; --b) {
    data.tau[velocity_index(b)] = data.f[b].n.z();
    data.f[model.parent[b]] += data.X_PB[b].act(data.f[b]);
  }
  data.tau.head<3>() = R * data.f[0].f;
  data.tau.segment<3>(3) = R * data.f[0].n;
  return data.tau;
}

const VelocityVector& nonlinear_effects(const Model& model, Data& data, const ConfigVector& q,
                                        const VelocityVector& v) noexcept {
  data.nle = rnea(model, data, q, v, VelocityVector::Zero());
  return data.nle;
}

}  // namespace icub::model
