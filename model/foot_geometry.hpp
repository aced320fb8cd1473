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

inline constexpr Foot other(Foot foot) { return foot == Foot::kLeft ? Foot::kRight : Foot::kLeft; }

// The sole frame's y toward the foot's outer side: +1 for the left foot, -1 for the right.
inline constexpr double outer_side(Foot foot) { return foot == Foot::kLeft ? 1.0 : -1.0; }

// A rectangle given in the left sole frame, for foot: the right foot's is its mirror image in y
// (as the feet are). Exact: a symmetric rectangle is the same for both.
inline constexpr FootRectangle for_foot(const FootRectangle& r_left, Foot foot) {
  return foot == Foot::kLeft
             ? r_left
             : FootRectangle{r_left.x_min, r_left.x_max, -r_left.y_max, -r_left.y_min};
}

}  // namespace icub::model
