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

}  // namespace icub::model
