#include "model/crba.hpp"

#include "model/detail/tree_pass.hpp"

namespace icub::model {

const MassMatrix& crba(const Model& model, Data& data, const ConfigVector& q) noexcept {
  detail::joint_placements(model, data, q);
  MassMatrix& M = data.M;
  for (int b = 0; b < kNumBodies; ++b) data.Ic[b] = model.inertia[b];

  for (int b = kNumBodies - 1; b > 0; --b) {
    // F = Ic S for S along z, then carried up the support chain.
    const Inertia& Ic = data.Ic[b];
    Force F{Vec3(-Ic.h.y(), Ic.h.x(), 0.0), Ic.I.col(2)};
    const int i = velocity_index(b);
    M(i, i) = F.n.z();
    int j = b;
    while (model.parent[j] > 0) {
      F = data.X_PB[j].act(F);
      j = model.parent[j];
      M(velocity_index(j), i) = M(i, velocity_index(j)) = F.n.z();
    }
    F = data.X_PB[j].act(F);  // into root coordinates
    M.block<3, 1>(0, i) = F.f;
    M.block<3, 1>(3, i) = F.n;

    const int p = model.parent[b];
    data.Ic[p] += Ic.expressed_in_parent(data.X_PB[b]);
  }
  M.topLeftCorner<6, 6>() = data.Ic[0].matrix();

  // Root rows and columns from root coordinates to mixed: v_root = diag(R^T, R^T) v_mixed.
  const Mat3& R = data.X_WB[0].R;
  for (int i = 6; i < kNv; ++i) {
    M.block<3, 1>(0, i) = R * M.block<3, 1>(0, i);
    M.block<3, 1>(3, i) = R * M.block<3, 1>(3, i);
  }
  M.block<3, 3>(0, 0) = R * M.block<3, 3>(0, 0) * R.transpose();
  M.block<3, 3>(0, 3) = R * M.block<3, 3>(0, 3) * R.transpose();
  M.block<3, 3>(3, 3) = R * M.block<3, 3>(3, 3) * R.transpose();
  M.block<3, 3>(3, 0) = M.block<3, 3>(0, 3).transpose();
  M.block<kNumJoints, 6>(6, 0) = M.block<6, kNumJoints>(0, 6).transpose();
  return M;
}

}  // namespace icub::model
