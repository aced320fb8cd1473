// Articulated-body algorithm: forward dynamics vdot = M(q)^-1 (tau - C(q, v) v - g(q)), mixed.
#pragma once

#include "model/data.hpp"

namespace icub::model {

// Accelerations for (q, v, tau).
//   tau: kNv generalised forces, same layout as rnea's output (root wrench in world axes about
//   the root origin, usually zero; external contact forces enter as J^T f).
//   Returns data.ddq (kNv, mixed: pddot_WB, omegadot_WB world, then joint accelerations).
const VelocityVector& aba(const Model& model, Data& data, const ConfigVector& q,
                          const VelocityVector& v, const VelocityVector& tau) noexcept;

// Spatial force on each body: world axes, moment about the world origin (so a force f_W at a
// world point p_W is {f_W, p_W x f_W}).
using BodyForces = std::array<Force, kNumBodies>;

// Accelerations with external forces on the bodies (contacts, pushes). Also writes data.X_WB.
const VelocityVector& aba(const Model& model, Data& data, const ConfigVector& q,
                          const VelocityVector& v, const VelocityVector& tau,
                          const BodyForces& f_ext_W) noexcept;

}  // namespace icub::model
