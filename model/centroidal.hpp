// Centre of mass and centroidal momentum (Orin and Goswami): h_G = A_G v, linear momentum and
// angular momentum about the CoM, world-aligned, for the mixed velocity v.
#pragma once

#include "model/data.hpp"

namespace icub::model {

// Total mass and CoM position. Requires forward_kinematics(q).
//   Writes data.mass_kg and data.p_WCom (m, world).
void center_of_mass(const Model& model, Data& data) noexcept;

// Composite inertias, CoM, the centroidal momentum matrix and the CoM Jacobian.
// Requires forward_kinematics(q).
//   Writes data.Ic, data.mass_kg, data.p_WCom, data.A_G (6 x kNv), data.J_WCom (3 x kNv).
void centroidal_map(const Model& model, Data& data) noexcept;

// Centroidal momentum and its bias Adot_G v (the momentum rate at zero vdot, gravity excluded).
// Requires forward_kinematics(q, v).
//   Writes data.mass_kg, data.p_WCom, data.v_WCom, data.h_G, data.Adot_G_v (world, about the CoM).
void centroidal_bias(const Model& model, Data& data) noexcept;

}  // namespace icub::model
