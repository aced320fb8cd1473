// Forward kinematics of every body and frame of interest.
#pragma once

#include "model/data.hpp"

namespace icub::model {

// Placements of all bodies and frames.
//   q: kNq configuration (unit quaternion).
//   Writes data.X_PB, data.X_WB (bodies in world), data.X_WF (frames of interest in world).
void forward_kinematics(const Model& model, Data& data, const ConfigVector& q) noexcept;

// Placements, plus body velocities and the accelerations at zero (mixed) vdot.
//   v: kNv mixed velocity.
//   Also writes data.v and data.a_bias (body spatial vectors in body coordinates).
void forward_kinematics(const Model& model, Data& data, const ConfigVector& q,
                        const VelocityVector& v) noexcept;

// Pose of a frame of interest in world. Requires forward_kinematics.
inline const Se3& frame_pose(const Data& data, Frame frame) noexcept {
  return data.X_WF[index(frame)];
}

}  // namespace icub::model
