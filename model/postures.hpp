// Named joint postures of the iCub (joint order of model::kJointNames).
#pragma once

#include <numbers>

#include "model/model.hpp"

namespace icub::model {

// The home posture of the iCub balancing controllers in simulation (deg): torso pitch, roll, yaw;
// each arm (shoulder pitch, roll, yaw, elbow); each leg (hip pitch, roll, yaw, knee, ankle pitch,
// roll). Within every joint's limits; CoM about 0.55 m above the soles.
inline constexpr double kHomePostureDeg[kNumJoints] = {
    -3, 0, 0,   -35.97, 29.97, 0.06, 50, -35.97, 29.97, 0.06, 50, 12,
    5,  0, -10, -1.6,   -5,    12,   5,  0,      -10,   -1.6, -5};

inline JointVector home_posture_rad() noexcept {
  JointVector q;
  for (int j = 0; j < kNumJoints; ++j) q[j] = kHomePostureDeg[j] * std::numbers::pi / 180.0;
  return q;
}

}  // namespace icub::model
