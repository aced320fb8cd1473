// Recursive Newton-Euler: inverse dynamics tau = M(q) vdot + C(q, v) v + g(q), mixed convention.
#pragma once

#include "model/data.hpp"

namespace icub::model {

// Generalised forces for (q, v, vdot).
//   q: kNq; v, vdot: kNv mixed. Returns data.tau (kNv): the first six are the world-frame
//   force (N) and moment about the root origin (N m) on the root; then joint torques (N m).
const VelocityVector& rnea(const Model& model, Data& data, const ConfigVector& q,
                           const VelocityVector& v, const VelocityVector& vdot) noexcept;

// Bias forces C(q, v) v + g(q) (rnea at zero vdot). Returns data.nle.
const VelocityVector& nonlinear_effects(const Model& model, Data& data, const ConfigVector& q,
                                        const VelocityVector& v) noexcept;

}  // namespace icub::model
