#include "sim/contact.hpp"

#include <algorithm>
#include <cmath>

namespace icub::sim {

using model::Vec3;

void update_contact(const ContactParams& params, const Vec3& p_W, const Vec3& pdot_W,
                    ContactPoint& c) noexcept {
  const double depth = -p_W.z();
  c.slipping = false;
  c.slip_m = 0.0;
  if (depth <= 0.0) {
    c = ContactPoint{};
    return;
  }
  if (!c.in_contact) {
    c.in_contact = true;
    c.anchor_W = {p_W.x(), p_W.y(), 0.0};
  }
  c.penetration_m = depth;

  // Normal: spring-damper while compressed, clamped so the ground never pulls.
  const double f_n =
      std::max(0.0, params.normal_stiffness_Npm * depth - params.normal_damping_Nspm * pdot_W.z());

  // Tangential: spring-damper to the anchor, within the friction cone.
  const Vec3 offset(p_W.x() - c.anchor_W.x(), p_W.y() - c.anchor_W.y(), 0.0);
  const Vec3 v_t(pdot_W.x(), pdot_W.y(), 0.0);
  Vec3 f_t = -params.tangential_stiffness_Npm * offset - params.tangential_damping_Nspm * v_t;
  const double f_max = params.friction_coefficient * f_n;
  const double f_t_norm = f_t.norm();
  if (f_t_norm > f_max) {
    f_t *= f_max / f_t_norm;
    // Drag the anchor so that the spring alone gives the clamped force.
    const Vec3 new_anchor = Vec3(p_W.x(), p_W.y(), 0.0) + f_t / params.tangential_stiffness_Npm;
    c.slip_m = (new_anchor - c.anchor_W).norm();
    c.slipping = c.slip_m > 0.0;
    c.anchor_W = new_anchor;
  }
  c.force_W = {f_t.x(), f_t.y(), f_n};
}

double contact_spring_energy(const ContactParams& params, const Vec3& p_W,
                             const ContactPoint& c) noexcept {
  if (!c.in_contact) return 0.0;
  const double d = std::max(0.0, -p_W.z());
  const Vec3 offset(p_W.x() - c.anchor_W.x(), p_W.y() - c.anchor_W.y(), 0.0);
  return 0.5 * params.normal_stiffness_Npm * d * d +
         0.5 * params.tangential_stiffness_Npm * offset.squaredNorm();
}

}  // namespace icub::sim
