#include "tests/tools/random_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace icub::testing {

model::ConfigVector RandomState::configuration() {
  const model::Model& m = model::icub_model();
  model::ConfigVector q;
  for (int i = 0; i < 3; ++i) q[i] = uniform(-1.0, 1.0);
  Eigen::Vector4d quat;
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 4; ++i) quat[i] = n01(rng_);
  quat.normalize();
  q.segment<4>(3) = quat;
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double lo = std::max(m.q_lower_rad[j], -std::numbers::pi);
    const double hi = std::min(m.q_upper_rad[j], std::numbers::pi);
    q[7 + j] = uniform(lo, hi);
  }
  return q;
}

model::VelocityVector RandomState::velocity(double scale) {
  model::VelocityVector v;
  for (int i = 0; i < model::kNv; ++i) v[i] = uniform(-scale, scale);
  return v;
}

model::ConfigVector integrate(const model::ConfigVector& q, const model::VelocityVector& v,
                              double dt) {
  model::ConfigVector out = q;
  out.head<3>() += dt * v.head<3>();
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  const Eigen::Vector3d w = v.segment<3>(3) * dt;  // world angular velocity: left multiply
  const double angle = w.norm();
  const Eigen::Quaterniond dq = angle > 0.0
                                    ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle))
                                    : Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond next = (dq * quat).normalized();
  out[3] = next.x();
  out[4] = next.y();
  out[5] = next.z();
  out[6] = next.w();
  out.tail<model::kNumJoints>() += dt * v.tail<model::kNumJoints>();
  return out;
}

}  // namespace icub::testing
