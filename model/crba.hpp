// Composite-rigid-body algorithm: the joint-space mass matrix in the mixed convention.
#pragma once

#include "model/data.hpp"

namespace icub::model {

// M(q): kNv x kNv, symmetric positive definite, mixed velocity coordinates, both triangles
// filled. Computes the joint placements itself.
//   Writes data.M, data.Ic, data.X_PB, data.X_WB[0].
const MassMatrix& crba(const Model& model, Data& data, const ConfigVector& q) noexcept;

}  // namespace icub::model
