#include "sim/crane.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace icub::sim {

using model::Vec3;

namespace {

void check(bool ok, const char* field, const char* expected) {
  if (!ok)
    throw std::invalid_argument(std::string("CraneConfig.") + field + ": expected " + expected);
}

}  // namespace

Crane::Crane(const CraneConfig& c) : config_(c) {
  if (!c.enabled) return;
  const auto finite = [](double x) { return std::isfinite(x); };
  check(finite(c.rest_length_m) && c.rest_length_m > 0.0, "rest_length_m", "a length > 0, m");
  check(finite(c.stiffness_Npm) && c.stiffness_Npm > 0.0, "stiffness_Npm", "a stiffness > 0, N/m");
  check(finite(c.damping_Nspm) && c.damping_Nspm >= 0.0, "damping_Nspm", "a damping >= 0, N s/m");
  check(finite(c.harness_damping_Nspm) && c.harness_damping_Nspm >= 0.0, "harness_damping_Nspm",
        "a damping >= 0, N s/m");
  check(finite(c.harness_angular_damping_Nmsprad) && c.harness_angular_damping_Nmsprad >= 0.0,
        "harness_angular_damping_Nmsprad", "a damping >= 0, N m s/rad");
  check(finite(c.attach_height_m), "attach_height_m", "a finite height, m");
  check(finite(c.slack_margin_m) && c.slack_margin_m > 0.0, "slack_margin_m", "a margin > 0, m");
}

void Crane::attach(int body, const Vec3& r_A, const Vec3& p_WHook) noexcept {
  if (!config_.enabled) return;
  body_ = body;
  r_A_ = r_A;
  p_WHook_ = p_WHook;
  lowering_speed_mps_ = 0.0;
  tension_N_ = stretch_m_ = 0.0;
  force_W_.setZero();
}

void Crane::detach() noexcept {
  body_ = -1;
  lowering_speed_mps_ = 0.0;
  tension_N_ = stretch_m_ = 0.0;
  force_W_.setZero();
}

bool Crane::lower(double speed_mps) noexcept {
  if (!attached() || !std::isfinite(speed_mps) || !(speed_mps > 0.0)) return false;
  lowering_speed_mps_ = speed_mps;
  return true;
}

model::Force Crane::step(const model::Data& data, double dt) noexcept {
  if (!attached()) return {};
  const model::Se3& X_WB = data.X_WB[body_];
  const model::Motion& vb = data.v[body_];
  const Vec3 p_W = X_WB.act(r_A_);
  const Vec3 pdot_W = X_WB.R * (vb.v + vb.w.cross(r_A_));
  const Vec3 hookdot_W(0.0, 0.0, -lowering_speed_mps_);

  const Vec3 rope = p_WHook_ - p_W;
  const double d = rope.norm();
  stretch_m_ = d - config_.rest_length_m;
  tension_N_ = 0.0;
  force_W_.setZero();
  model::Force w;
  if (stretch_m_ > 0.0) {
    const Vec3 u = rope / d;  // towards the hook
    const double ddot = u.dot(hookdot_W - pdot_W);
    tension_N_ = std::max(0.0, config_.stiffness_Npm * stretch_m_ + config_.damping_Nspm * ddot);
    force_W_ = tension_N_ * u;
    // The harness damps only while it hangs on the rope.
    force_W_.x() -= config_.harness_damping_Nspm * pdot_W.x();
    force_W_.y() -= config_.harness_damping_Nspm * pdot_W.y();
    w.f = force_W_;
    w.n = p_W.cross(force_W_) - config_.harness_angular_damping_Nmsprad * (X_WB.R * vb.w);
  }

  // The hook: down at the lowering speed until the rope is slack by the margin.
  if (lowering()) {
    p_WHook_.z() -= lowering_speed_mps_ * dt;
    if (-stretch_m_ >= config_.slack_margin_m) lowering_speed_mps_ = 0.0;
  }
  return w;
}

}  // namespace icub::sim
