#include "model/jacobian.hpp"

namespace icub::model {

void frame_jacobian(const Model& model, const Data& data, Frame frame,
                    FrameJacobian& J_WF) noexcept {
  const int k = index(frame);
  const Vec3& p_WF = data.X_WF[k].p;
  J_WF.setZero();

  // Root: pdot_F = pdot_B + omega x (p_F - p_B).
  J_WF.block<3, 3>(0, 0).setIdentity();
  J_WF.block<3, 3>(0, 3) = -skew(p_WF - data.X_WB[0].p);
  J_WF.block<3, 3>(3, 3).setIdentity();

  // Each supporting joint: axis z_W of its body at p_WB.
  for (int b = model.frame_body[k]; b > 0; b = model.parent[b]) {
    const Vec3 z_W = data.X_WB[b].R.col(2);
    J_WF.block<3, 1>(0, velocity_index(b)) = z_W.cross(p_WF - data.X_WB[b].p);
    J_WF.block<3, 1>(3, velocity_index(b)) = z_W;
  }
}

namespace {

// Classical (linear, angular) of a point r on a body with spatial motion m, body coordinates.
// For accelerations, pass the velocity too: the linear part gains omega x v_point.
Vec6 point_classical(const Se3& X_WB, const Vec3& r, const Motion& a, const Motion& v) noexcept {
  const Vec3 v_point = v.v + v.w.cross(r);
  const Vec3 a_point = a.v + a.w.cross(r) + v.w.cross(v_point);
  Vec6 out;
  out << X_WB.R * a_point, X_WB.R * a.w;
  return out;
}

}  // namespace

Vec6 frame_jdot_v(const Model& model, const Data& data, Frame frame) noexcept {
  const int k = index(frame);
  const int b = model.frame_body[k];
  return point_classical(data.X_WB[b], model.X_AF[k].p, data.a_bias[b], data.v[b]);
}

Vec6 frame_velocity(const Model& model, const Data& data, Frame frame) noexcept {
  const int k = index(frame);
  const int b = model.frame_body[k];
  const Motion& v = data.v[b];
  const Mat3& R = data.X_WB[b].R;
  Vec6 out;
  out << R * (v.v + v.w.cross(model.X_AF[k].p)), R * v.w;
  return out;
}

}  // namespace icub::model
