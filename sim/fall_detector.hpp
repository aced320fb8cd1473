// Fall detection (docs/design.md, simulator): a fall is the base below a height, the base tilted
// beyond an angle, or any link other than the soles touching the ground.
//
// "Touching" is judged without collision geometry (the model has none besides the foot boxes):
// a body other than the two foot bodies (the bodies that carry l_sole and r_sole) touches when
// its origin or its centre of mass is below the contact plane (z = 0) plus a margin. Body origins
// sit on the joint axes, so the margin stands for the link's half-thickness around them.
#pragma once

#include "model/data.hpp"

namespace icub::sim {

struct FallThresholds {
  double min_base_height_m = 0.30;  // root_link origin above the contact plane (0.62 m standing)
  double max_tilt_deg = 45.0;       // angle between root_link's z axis and the world's z
  double touch_margin_m = 0.02;     // a body origin or CoM below this height touches the ground
};

enum class FallReason : int { kNone = 0, kBaseLow, kBaseTilted, kLinkTouching };

struct FallStatus {
  bool fallen = false;
  FallReason reason = FallReason::kNone;  // the first reason found, in the order above
  int body = -1;                          // the touching body (kLinkTouching), else -1
  double base_height_m = 0.0;             // root origin z, world
  double tilt_deg = 0.0;                  // root z axis to world z
};

// Checks the state whose placements data holds (model::forward_kinematics(model, data, q) done).
[[nodiscard]] FallStatus detect_fall(const model::Model& model, const model::Data& data,
                                     const FallThresholds& thresholds) noexcept;

// "none", "base low", "base tilted", "link touching".
const char* to_string(FallReason reason) noexcept;

}  // namespace icub::sim
