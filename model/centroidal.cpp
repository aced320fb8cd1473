#include "model/centroidal.hpp"

namespace icub::model {
namespace {

// A spatial force in root coordinates, moved to the CoM with world axes.
Vec6 root_force_at_com(const Se3& X_WRoot, const Vec3& p_WCom, const Force& F) noexcept {
  const Vec3 f_W = X_WRoot.R * F.f;
  Vec6 out;
  out << f_W, X_WRoot.R * F.n + (X_WRoot.p - p_WCom).cross(f_W);
  return out;
}

}  // namespace

void center_of_mass(const Model& model, Data& data) noexcept {
  double m = 0.0;
  Vec3 mc = Vec3::Zero();
  for (int b = 0; b < kNumBodies; ++b) {
    const Inertia& I = model.inertia[b];
    m += I.m;
    mc += I.m * data.X_WB[b].p + data.X_WB[b].R * I.h;
  }
  data.mass_kg = m;
  data.p_WCom = mc / m;
}

void centroidal_map(const Model& model, Data& data) noexcept {
  // Composite inertias, leaves to root.
  for (int b = 0; b < kNumBodies; ++b) data.Ic[b] = model.inertia[b];
  for (int b = kNumBodies - 1; b > 0; --b) {
    data.Ic[model.parent[b]] += data.Ic[b].expressed_in_parent(data.X_PB[b]);
  }
  const Inertia& I0 = data.Ic[0];
  const Se3& X_W0 = data.X_WB[0];
  const double m = I0.m;
  const Vec3 c0 = I0.com();
  data.mass_kg = m;
  data.p_WCom = X_W0.act(c0);

  // Root columns: linear momentum m (pdot + omega x (c - p)); angular momentum about the CoM is
  // the whole-body rotational inertia about the CoM times omega.
  const Mat3 I_com_0 = I0.I + m * skew(c0) * skew(c0);
  data.A_G.block<3, 3>(0, 0) = m * Mat3::Identity();
  data.A_G.block<3, 3>(0, 3) = -m * skew(data.p_WCom - X_W0.p);
  data.A_G.block<3, 3>(3, 0).setZero();
  data.A_G.block<3, 3>(3, 3) = X_W0.R * I_com_0 * X_W0.R.transpose();

  // Joint columns: momentum of the subtree moving about the joint axis, moved to the CoM.
  for (int b = 1; b < kNumBodies; ++b) {
    const Inertia& Ic = data.Ic[b];
    const Se3& X = data.X_WB[b];
    const Vec3 f_A(-Ic.h.y(), Ic.h.x(), 0.0);  // -h x z
    const Vec3 f_W = X.R * f_A;
    data.A_G.block<3, 1>(0, velocity_index(b)) = f_W;
    data.A_G.block<3, 1>(3, velocity_index(b)) = X.R * Ic.I.col(2) + (X.p - data.p_WCom).cross(f_W);
  }
  data.J_WCom = data.A_G.topRows<3>() / m;
}

void centroidal_bias(const Model& model, Data& data) noexcept {
  // Momentum and its rate (at zero vdot) of every body, summed into the root.
  for (int b = 0; b < kNumBodies; ++b) {
    const Inertia& I = model.inertia[b];
    const Force hb = I * data.v[b];
    data.h[b] = hb;
    data.f[b] = I * data.a_bias[b] + cross(data.v[b], hb);
  }
  for (int b = kNumBodies - 1; b > 0; --b) {
    const int p = model.parent[b];
    data.h[p] += data.X_PB[b].act(data.h[b]);
    data.f[p] += data.X_PB[b].act(data.f[b]);
  }
  center_of_mass(model, data);
  const Se3& X_W0 = data.X_WB[0];
  data.h_G = root_force_at_com(X_W0, data.p_WCom, data.h[0]);
  data.Adot_G_v = root_force_at_com(X_W0, data.p_WCom, data.f[0]);
  data.v_WCom = data.h_G.head<3>() / data.mass_kg;
}

}  // namespace icub::model
