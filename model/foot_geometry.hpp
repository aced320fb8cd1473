// Foot geometry shared by the simulator's contact and the controller: the one contact plane and
// the foot rectangles, in each sole frame (x forward, y left, z up).
//
// From the reference URDF's foot collision boxes (0.16 x 0.072 x 0.001 m): in l_sole the box spans
// x [-0.0535, 0.1065], y [-0.031, 0.041] and its bottom lies 10.5 mm below the sole origin; the
// right foot is the mirror image in y. The contact plane is that bottom.
#pragma once

#include <array>

#include "model/model.hpp"

namespace icub::model {

enum class Foot : int { kLeft = 0, kRight = 1 };

inline constexpr double kSoleAboveContactPlane_m = 0.0105;

struct FootRectangle {
  double x_min, x_max, y_min, y_max;  // m, sole frame
};

// The physical box outline (the simulator's contact corners).
inline constexpr std::array<FootRectangle, 2> kFootBox = {{
    {-0.0535, 0.1065, -0.031, 0.041},  // left
    {-0.0535, 0.1065, -0.041, 0.031},  // right
}};

// Contact corner c (0..3) of a foot in its sole frame, on the contact plane.
inline Vec3 foot_corner(Foot foot, int c) noexcept {
  const FootRectangle& r = kFootBox[static_cast<int>(foot)];
  return {(c & 1) ? r.x_max : r.x_min, (c & 2) ? r.y_max : r.y_min, -kSoleAboveContactPlane_m};
}

inline constexpr Frame sole_frame(Foot foot) {
  return foot == Foot::kLeft ? Frame::kLeftSole : Frame::kRightSole;
}

}  // namespace icub::model
