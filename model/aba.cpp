#include "model/aba.hpp"

#include <Eigen/Cholesky>

#include "model/detail/tree_pass.hpp"

namespace icub::model {
namespace {

// Y^T I Y for the motion transform Y = X^-1 (parent to child): the articulated inertia I of the
// child expressed in the parent. With I = [A B; B^T C] (linear-first) and X = (R, p):
//   Y = [R^T, -R^T S(p); 0, R^T], so first rotate, then shift by p.
Mat6 inertia_to_parent(const Se3& X, const Mat6& I) noexcept {
  const Mat3& R = X.R;
  const Mat3 A = R * I.topLeftCorner<3, 3>() * R.transpose();
  const Mat3 B = R * I.topRightCorner<3, 3>() * R.transpose();
  const Mat3 C = R * I.bottomRightCorner<3, 3>() * R.transpose();
  // Shift: Yp = [I, -S(p); 0, I]; Yp^T [A B; B^T C] Yp.
  const Mat3 Sp = skew(X.p);
  const Mat3 ASp = A * Sp;
  const Mat3 B2 = B - ASp;  // top-right: -A S(p) + B
  Mat6 out;
  out.topLeftCorner<3, 3>() = A;
  out.topRightCorner<3, 3>() = B2;
  out.bottomLeftCorner<3, 3>() = B2.transpose();
  // bottom-right: S(p) A S(p) ... = C - S(p)^T... expand: (-S(p))^T A (-S(p)) + (-S(p))^T B + B^T
  // (-S(p)) + C
  out.bottomRightCorner<3, 3>() = C + Sp * B - B.transpose() * Sp - Sp * ASp;
  return out;
}

Vec6 force_to_parent(const Se3& X, const Vec6& f) noexcept {
  const Force F = X.act(Force{f.head<3>(), f.tail<3>()});
  return F.to_vector();
}

const VelocityVector& aba_impl(const Model& model, Data& data, const ConfigVector& q,
                               const VelocityVector& v, const VelocityVector& tau,
                               const BodyForces* f_ext_W) noexcept {
  detail::joint_placements(model, data, q);
  const Mat3& R = data.X_WB[0].R;

  // Velocities, velocity-product accelerations and rigid-body bias forces, root to leaves.
  // Gravity is left out here and added to the root at the end (a uniform field only shifts
  // every spatial acceleration by the same spatial vector).
  data.v[0] = detail::base_velocity(R, v);
  for (int b = 0; b < kNumBodies; ++b) {
    if (b > 0) {
      const double qd = v[velocity_index(b)];
      data.v[b] = data.X_PB[b].act_inv(data.v[model.parent[b]]) + detail::joint_motion(qd);
      data.c[b] = detail::cross_joint(data.v[b], qd);
    }
    const Inertia& I = model.inertia[b];
    data.IA[b] = I.matrix();
    data.pA[b] = cross(data.v[b], I * data.v[b]).to_vector();
    if (f_ext_W != nullptr) {
      if (b > 0) data.X_WB[b] = data.X_WB[model.parent[b]] * data.X_PB[b];
      data.pA[b] -= data.X_WB[b].act_inv((*f_ext_W)[b]).to_vector();
    }
  }

  // Articulated inertias, leaves to root.
  for (int b = kNumBodies - 1; b > 0; --b) {
    const Vec6 U = data.IA[b].col(5);
    const double D = U[5];
    const double u = tau[velocity_index(b)] - data.pA[b][5];
    data.U[b] = U;
    data.D[b] = D;
    data.u[b] = u;
    const Mat6 Ia = data.IA[b] - U * U.transpose() / D;
    const Vec6 pa = data.pA[b] + Ia * data.c[b].to_vector() + U * (u / D);
    const int p = model.parent[b];
    data.IA[p] += inertia_to_parent(data.X_PB[b], Ia);
    data.pA[p] += force_to_parent(data.X_PB[b], pa);
  }

  // Root: IA_0 a_0 + pA_0 = f_0, with f_0 the applied root wrench in root coordinates.
  Vec6 f0;
  f0 << R.transpose() * tau.head<3>(), R.transpose() * tau.segment<3>(3);
  const Vec6 a0 = data.IA[0].llt().solve(f0 - data.pA[0]);
  data.a[0] = {a0.head<3>(), a0.tail<3>()};

  // Accelerations, root to leaves.
  for (int b = 1; b < kNumBodies; ++b) {
    Motion a = data.X_PB[b].act_inv(data.a[model.parent[b]]) + data.c[b];
    const double qdd = (data.u[b] - data.U[b].dot(a.to_vector())) / data.D[b];
    a.w.z() += qdd;
    data.a[b] = a;
    data.ddq[velocity_index(b)] = qdd;
  }

  // Root back to mixed, with gravity: a_0 = a_0' + (R^T g, 0).
  const Motion& vB = data.v[0];
  const Vec3 a_lin = data.a[0].v + R.transpose() * model.gravity_W;
  data.ddq.head<3>() = R * (a_lin + vB.w.cross(vB.v));
  data.ddq.segment<3>(3) = R * data.a[0].w;
  return data.ddq;
}

}  // namespace

const VelocityVector& aba(const Model& model, Data& data, const ConfigVector& q,
                          const VelocityVector& v, const VelocityVector& tau) noexcept {
  return aba_impl(model, data, q, v, tau, nullptr);
}

const VelocityVector& aba(const Model& model, Data& data, const ConfigVector& q,
                          const VelocityVector& v, const VelocityVector& tau,
                          const BodyForces& f_ext_W) noexcept {
  return aba_impl(model, data, q, v, tau, &f_ext_W);
}

}  // namespace icub::model
