// The support polygon of the feet on the ground, for the stepping decisions from two feet: the
// convex hull of the feet's control rectangles (ContactParameters::cop_rectangle, model::for_foot),
// where the QP can put the global CoP, and how far a point (the ICP) lies outside it.
//
// Frames and units: world W, z up; ground-plane points are world (x, y) in m, Eigen::Vector2d.
// Fixed size (at most two rectangles, eight corners), pure, noexcept, no heap.
#pragma once

#include <array>

#include "control/capture_point.hpp"
#include "model/foot_geometry.hpp"

namespace icub::control {

struct SupportPolygon {
  static constexpr int kMaxVertices = 8;
  std::array<Eigen::Vector2d, kMaxVertices> vertices_W{};  // counter-clockwise, world xy, m
  int size = 0;                                            // 0: empty (invalid inputs)
};

// The hull of one or two rectangles: rectangle_left_sole in the left sole frame (mirrored for the
// right foot), soles the planar poses of the feet (left, right), on which feet are on the ground.
SupportPolygon support_polygon(const model::FootRectangle& rectangle_left_sole,
                               const std::array<PlanarPose, 2>& soles,
                               const std::array<bool, 2>& on_ground) noexcept;

// The hull of the rectangle of one foot at a pose and the rectangle of another foot at another:
// the support a step would make (stance where it is, swing where it lands).
SupportPolygon support_polygon_of(const model::FootRectangle& rectangle_left_sole,
                                  model::Foot stance, const PlanarPose& X_WStance,
                                  const PlanarPose& X_WSwing) noexcept;

// The signed distance of p_W from the polygon, m: > 0 outside (to the nearest boundary point),
// <= 0 inside (minus the distance to the nearest edge). nearest_W, when given, gets the nearest
// boundary point. An empty polygon: +infinity.
double outside_distance(const SupportPolygon& polygon, const Eigen::Vector2d& p_W,
                        Eigen::Vector2d* nearest_W = nullptr) noexcept;

}  // namespace icub::control
