// Ground contact at one point: a compliant normal force that never pulls and Coulomb friction
// with a stick/slip anchor. The contact plane is z = 0 of the world (model/foot_geometry.hpp).
//
// Stick: the tangential force is a spring-damper to an anchor fixed on the plane. Slip: when that
// force would leave the friction cone, it is clamped to mu f_n and the anchor is dragged so the
// spring alone gives the clamped force. The anchor is set where the point first touches.
#pragma once

#include "model/spatial.hpp"
#include "sim/sim_config.hpp"

namespace icub::sim {

struct ContactPoint {
  bool in_contact = false;
  bool slipping = false;                       // the anchor moved in the last update
  model::Vec3 anchor_W = model::Vec3::Zero();  // on the plane (z = 0)
  model::Vec3 force_W = model::Vec3::Zero();   // on the robot, N
  double penetration_m = 0.0;                  // > 0 below the plane
  double slip_m = 0.0;                         // distance the anchor moved in the last update
};

// Updates the contact state and force for a point at p_W moving with pdot_W.
void update_contact(const ContactParams& params, const model::Vec3& p_W, const model::Vec3& pdot_W,
                    ContactPoint& c) noexcept;

// Elastic energy stored in the contact's normal and tangential springs, J.
double contact_spring_energy(const ContactParams& params, const model::Vec3& p_W,
                             const ContactPoint& c) noexcept;

}  // namespace icub::sim
