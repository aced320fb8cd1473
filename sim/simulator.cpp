#include "sim/simulator.hpp"

#include <algorithm>
#include <cmath>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"

namespace icub::sim {

using model::Vec3;

namespace {

// q advanced by v over dt: world angular velocity, so the rotation increment multiplies on the
// left; the quaternion is renormalised every step.
void integrate_configuration(model::ConfigVector& q, const model::VelocityVector& v,
                             double dt) noexcept {
  q.head<3>() += dt * v.head<3>();
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  const Vec3 w = v.segment<3>(3) * dt;
  const double angle = w.norm();
  Eigen::Quaterniond next = quat;
  if (angle > 0.0) next = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) * quat;
  next.normalize();
  q.segment<4>(3) << next.x(), next.y(), next.z(), next.w();
  q.tail<model::kNumJoints>() += dt * v.tail<model::kNumJoints>();
}

}  // namespace

Simulator::Simulator(const model::Model& model, const SimConfig& config)
    : model_(model), config_(config), crane_(config.crane) {
  if (!config_.gravity) model_.gravity_W.setZero();
  damping_Nmsprad_ = config_.joints.damping_from_urdf
                         ? model_.damping_Nmsprad
                         : model::JointVector::Constant(config_.joints.damping_Nmsprad);
  reset(model::neutral_configuration(), model::VelocityVector::Zero());
}

void Simulator::reset(const model::ConfigVector& q, const model::VelocityVector& v) noexcept {
  state_ = SimState{};
  state_.q = q;
  state_.v = v;
  f_ext_W_ = {};
  crane_.detach();
  divergence_ = Divergence::kNone;
  diverged_at_s_ = -1.0;
  model::forward_kinematics(model_, data_, q, v);
  data_.a = {};  // no stale accelerations from a previous run before the first step
}

void Simulator::reset_standing(const model::JointVector& q_joints) noexcept {
  model::ConfigVector q = model::neutral_configuration();
  q.tail<model::kNumJoints>() = q_joints;
  model::forward_kinematics(model_, data_, q);
  // Level the left sole: world axes = its axes (x forward, z up).
  const model::Se3& X_BS = model::frame_pose(data_, model::Frame::kLeftSole);  // root = world here
  const model::Mat3 R_WB = X_BS.R.transpose();
  Eigen::Quaterniond quat(R_WB);
  quat.normalize();
  q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
  model::forward_kinematics(model_, data_, q);
  // Origin on the ground midway between the soles; the lowest corner on the contact plane.
  const Vec3 mid = 0.5 * (model::frame_pose(data_, model::Frame::kLeftSole).p +
                          model::frame_pose(data_, model::Frame::kRightSole).p);
  double z_min = 1e9;
  for (int k = 0; k < kNumContacts; ++k) {
    const model::Se3& X =
        model::frame_pose(data_, model::sole_frame(static_cast<model::Foot>(k / 4)));
    z_min = std::min(z_min, X.act(contact_corner(k)).z());
  }
  q.head<3>() -= Vec3(mid.x(), mid.y(), z_min);
  reset(q, model::VelocityVector::Zero());
}

void Simulator::reset_hanging(const model::JointVector& q_joints, double clearance_m) noexcept {
  reset_standing(q_joints);
  model::ConfigVector q = state_.q;
  q.z() += clearance_m;
  reset(q, model::VelocityVector::Zero());
  model::center_of_mass(model_, data_);
  const model::Frame chest = model::Frame::kChest;
  const int b = model_.frame_body[model::index(chest)];
  const model::Se3& X_WB = data_.X_WB[b];
  const Vec3 p_WChest = X_WB.act(model_.X_AF[model::index(chest)].p);
  const Vec3 p_W(data_.p_WCom.x(), data_.p_WCom.y(), p_WChest.z() + config_.crane.attach_height_m);
  const Vec3 r_A = X_WB.R.transpose() * (p_W - X_WB.p);
  // The static stretch: the rope carries the weight.
  const double weight_N = -model_.total_mass_kg * model_.gravity_W.z();
  const double length =
      config_.crane.rest_length_m + std::max(0.0, weight_N) / config_.crane.stiffness_Npm;
  crane_.attach(b, r_A, p_W + Vec3(0.0, 0.0, length));
}

void Simulator::set_torque_command(const model::JointVector& tau_Nm) noexcept {
  state_.tau_command_Nm = tau_Nm.cwiseMax(-model_.torque_limit_Nm).cwiseMin(model_.torque_limit_Nm);
}

bool Simulator::add_push(const Push& push) noexcept {
  if (num_pushes_ >= kMaxPushes) return false;
  Push p = push;
  if (p.body < 0) p.body = model_.frame_body[model::index(model::Frame::kChest)];
  p.direction_W.normalize();
  pushes_[num_pushes_++] = p;
  return true;
}

const char* to_string(Divergence d) noexcept {
  switch (d) {
    case Divergence::kNone:
      return "none";
    case Divergence::kNonFinite:
      return "a non-finite state";
    case Divergence::kSpeed:
      return "a velocity beyond 100 m/s or rad/s";
    case Divergence::kPenetration:
      return "a sole corner 0.1 m in the ground";
  }
  return "?";
}

void Simulator::step() noexcept {
  const double dt = config_.period_s / config_.substeps;
  for (int i = 0; i < config_.substeps && divergence_ == Divergence::kNone; ++i) {
    physics_step(dt);
    check_divergence();
  }
}

void Simulator::check_divergence() noexcept {
  Divergence d = Divergence::kNone;
  if (!state_.q.allFinite() || !state_.v.allFinite() || !state_.vdot.allFinite()) {
    d = Divergence::kNonFinite;
  } else if (state_.v.cwiseAbs().maxCoeff() > kMaxSpeed) {
    d = Divergence::kSpeed;
  } else {
    for (const ContactPoint& c : state_.contacts) {
      if (c.penetration_m > kMaxPenetration_m) d = Divergence::kPenetration;
    }
  }
  if (d == Divergence::kNone) return;
  divergence_ = d;
  diverged_at_s_ = state_.time_s;
}

void Simulator::physics_step(double dt) noexcept {
  model::ConfigVector& q = state_.q;
  model::VelocityVector& v = state_.v;
  model::forward_kinematics(model_, data_, q, v);
  f_ext_W_ = {};

  // Contacts at the foot corners.
  for (int k = 0; k < kNumContacts; ++k) {
    ContactPoint& c = state_.contacts[k];
    if (!config_.contact_enabled) {
      c = ContactPoint{};
      continue;
    }
    const model::Frame sole = model::sole_frame(static_cast<model::Foot>(k / 4));
    const int b = model_.frame_body[model::index(sole)];
    const model::Se3& X_WB = data_.X_WB[b];
    const Vec3 r_A = model_.X_AF[model::index(sole)].act(contact_corner(k));
    const Vec3 p_W = X_WB.act(r_A);
    const model::Motion& vb = data_.v[b];
    const Vec3 pdot_W = X_WB.R * (vb.v + vb.w.cross(r_A));
    update_contact(config_.contact, p_W, pdot_W, c);
    if (c.in_contact) f_ext_W_[b] += model::Force{c.force_W, p_W.cross(c.force_W)};
  }

  // Pushes: the mean force of the rectangular profile over this sub-step [t, t + dt), so that the
  // impulse delivered is F * duration exactly, whatever the window's alignment with the sub-steps
  // (sampling the profile at t would add or drop a whole sub-step where the accumulated t lands
  // just below a window end).
  state_.push_force_W.setZero();
  const double t0 = state_.time_s;
  for (int i = 0; i < num_pushes_; ++i) {
    const Push& p = pushes_[i];
    const double overlap = std::min(t0 + dt, p.start_s + p.duration_s) - std::max(t0, p.start_s);
    if (!(overlap > 0.0)) continue;
    const Vec3 f = (p.force_N * overlap / dt) * p.direction_W;
    const Vec3 p_W = data_.X_WB[p.body].act(model_.R_BA[p.body].transpose() * p.p_BPoint);
    f_ext_W_[p.body] += model::Force{f, p_W.cross(f)};
    state_.push_force_W += f;
  }

  // The crane's rope and harness (only when hung on it).
  if (crane_.attached()) {
    const model::Force w = crane_.step(data_, dt);
    f_ext_W_[crane_.body()] += w;
    state_.crane_force_W = w.f;
  }

  // Actuators: exact first-order lag towards the saturated command, advanced over this step
  // before the dynamics, so that the torque the step applies is tau_actuator_Nm (the state then
  // reports the torque behind its vdot) and a zero time constant applies the command at once.
  const JointParams& jp = config_.joints;
  const double T = jp.actuator_time_constant_s;
  const double alpha = T > 0.0 ? 1.0 - std::exp(-dt / T) : 1.0;
  state_.tau_actuator_Nm += alpha * (state_.tau_command_Nm - state_.tau_actuator_Nm);

  // Joint friction, stops and velocity limits, then the dynamics.
  state_.velocity_limited_joints = 0;
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double qj = q[7 + j];
    const double qd = v[6 + j];
    double tau = -damping_Nmsprad_[j] * qd;
    if (jp.coulomb_Nm > 0.0) tau -= jp.coulomb_Nm * std::tanh(qd / jp.coulomb_width_radps);
    if (qj > model_.q_upper_rad[j]) {
      tau -= jp.stop_stiffness_Nmprad * (qj - model_.q_upper_rad[j]) +
             jp.stop_damping_Nmsprad * std::max(0.0, qd);
    } else if (qj < model_.q_lower_rad[j]) {
      tau += jp.stop_stiffness_Nmprad * (model_.q_lower_rad[j] - qj) -
             jp.stop_damping_Nmsprad * std::min(0.0, qd);
    }
    const double limit = model_.velocity_limit_radps[j];
    if (jp.velocity_limits && std::abs(qd) > limit) {
      const double s = qd > 0.0 ? 1.0 : -1.0;
      if (state_.tau_actuator_Nm[j] * s > 0.0) tau -= state_.tau_actuator_Nm[j];
      tau -= jp.velocity_limit_damping_Nmsprad * (qd - s * limit);
      ++state_.velocity_limited_joints;
    }
    state_.tau_friction_Nm[j] = tau;
  }
  model::VelocityVector tau = model::VelocityVector::Zero();
  tau.tail<model::kNumJoints>() = state_.tau_actuator_Nm + state_.tau_friction_Nm;
  state_.vdot = model::aba(model_, data_, q, v, tau, f_ext_W_);

  // Semi-implicit Euler: velocity first, then the configuration with the new velocity.
  v += dt * state_.vdot;
  integrate_configuration(q, v, dt);

  state_.time_s += dt;
}

}  // namespace icub::sim
