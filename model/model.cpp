#include "model/model.hpp"

#include <algorithm>
#include <cmath>

#include "model/torque_limits.hpp"

namespace icub::model {
namespace {

Se3 to_se3(const RawTransform& t) noexcept {
  Se3 X;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.R(r, c) = t.R[3 * r + c];
    X.p(r) = t.p[r];
  }
  return X;
}

// Rotation whose +z column is the unit axis a: R_BA maps the A frame (axis = z) to the body.
Mat3 align_z_to(const Vec3& a) noexcept {
  return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), a).normalized().toRotationMatrix();
}

}  // namespace

Model make_model() noexcept {
  Model m;
  for (int b = 0; b < kNumBodies; ++b) {
    const RawBody& raw = generated::kBodies[b];
    m.parent[b] = raw.parent;
    m.R_BA[b] = b == 0 ? Mat3::Identity()
                       : align_z_to(Vec3(raw.axis_J[0], raw.axis_J[1], raw.axis_J[2]).normalized());
    m.support[b] = (1u << b) | (raw.parent >= 0 ? m.support[raw.parent] : 0u);

    // Joint placement in the parent's A frame, followed by the change to this body's A frame:
    // X_{P_A J_A} = R_{BA,P}^T X_PJ R_{BA}, so the joint rotates about z.
    if (b > 0) {
      const Se3 X = to_se3(raw.X_PJ);
      const Mat3& R_parent = m.R_BA[raw.parent];
      m.X_PJ[b] = {R_parent.transpose() * X.R * m.R_BA[b], R_parent.transpose() * X.p};
    }

    const double* I = raw.I_Com;
    Mat3 I_com;
    I_com << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
    const Mat3& R = m.R_BA[b];
    const Vec3 c_A = R.transpose() * Vec3(raw.p_BCom[0], raw.p_BCom[1], raw.p_BCom[2]);
    m.inertia[b] = Inertia::from_com(raw.mass, c_A, R.transpose() * I_com * R);
    m.total_mass_kg += raw.mass;
  }

  for (int k = 0; k < kNumFrames; ++k) {
    const RawFrame& raw = generated::kFrames[k];
    m.frame_body[k] = raw.body;
    const Se3 X_BF = to_se3(raw.X_BF);
    const Mat3& R = m.R_BA[raw.body];
    m.X_AF[k] = {R.transpose() * X_BF.R, R.transpose() * X_BF.p};
  }

  for (int j = 0; j < kNumJoints; ++j) {
    const RawJointLimits& l = generated::kJointLimits[j];
    m.q_lower_rad[j] = l.lower_rad;
    m.q_upper_rad[j] = l.upper_rad;
    m.effort_limit_Nm[j] = l.effort_Nm;
    m.velocity_limit_radps[j] = l.velocity_radps;
    m.damping_Nmsprad[j] = l.damping_Nmsprad;
    m.friction_Nm[j] = l.friction_Nm;
    m.torque_limit_Nm[j] = l.effort_Nm;
    for (const ConfiguredTorqueLimit& c : kConfiguredTorqueLimits) {
      if (c.joint == kJointNames[j]) m.torque_limit_Nm[j] = std::min(l.effort_Nm, c.limit_Nm);
    }
  }
  return m;
}

const Model& icub_model() noexcept {
  static const Model model = make_model();
  return model;
}

int joint_index(std::string_view name) noexcept {
  for (int j = 0; j < kNumJoints; ++j) {
    if (name == kJointNames[j]) return j;
  }
  return -1;
}

ConfigVector neutral_configuration() noexcept {
  ConfigVector q = ConfigVector::Zero();
  q[6] = 1.0;  // quaternion w
  return q;
}

}  // namespace icub::model
