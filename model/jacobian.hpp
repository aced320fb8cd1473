// Frame Jacobians in the mixed convention: J v = (pdot_WF, omega_WF), both in world coordinates.
#pragma once

#include "model/data.hpp"

namespace icub::model {

// J_WF: 6 x kNv, rows linear then angular velocity of the frame, world-aligned. Columns of
// joints that do not support the frame are zero. Requires forward_kinematics(q).
void frame_jacobian(const Model& model, const Data& data, Frame frame,
                    FrameJacobian& J_WF) noexcept;

// Jdot v of the frame: its classical acceleration (origin, world; angular, world) at zero
// vdot. Requires forward_kinematics(q, v).
Vec6 frame_jdot_v(const Model& model, const Data& data, Frame frame) noexcept;

// (pdot_WF, omega_WF) of the frame, world-aligned. Requires forward_kinematics(q, v).
Vec6 frame_velocity(const Model& model, const Data& data, Frame frame) noexcept;

}  // namespace icub::model
