// Distances between the simple shapes of a clearance check: segments (the axes of capsules) and
// oriented boxes. Exact up to rounding: closest points between two segments in closed form, a
// segment to a box by minimising the squared distance over the pieces on which the same faces
// are passed (a quadratic on each), two boxes from their edges (the nearest points of two
// disjoint convex polyhedra can be taken with one of them on an edge). A capsule's clearance is
// its axis's distance less its radius.
//
// Frames and units: every shape in one frame, m. Pure, noexcept, no heap.
#pragma once

#include "model/spatial.hpp"

namespace icub::hil {

struct Segment {
  model::Vec3 a = model::Vec3::Zero(), b = model::Vec3::Zero();
};

// A box: its centre and axes (pose.p, pose.R's columns) and its half sizes along those axes.
struct OrientedBox {
  model::Se3 pose;
  model::Vec3 half_size = model::Vec3::Zero();  // m, >= 0
};

// The nearest points of two segments: p = a.a + s (a.b - a.a), q = b.a + t (b.b - b.a).
struct SegmentsNearest {
  double distance_m = 0.0;
  double s = 0.0, t = 0.0;  // in [0, 1]
};

SegmentsNearest segment_segment_nearest(const Segment& a, const Segment& b) noexcept;
inline double segment_segment_distance(const Segment& a, const Segment& b) noexcept {
  return segment_segment_nearest(a, b).distance_m;
}

// 0 inside the box.
double point_box_distance(const model::Vec3& p, const OrientedBox& box) noexcept;
// 0 where the segment meets the box; t (optional): the segment's parameter of a nearest point.
double segment_box_distance(const Segment& s, const OrientedBox& box, double* t = nullptr) noexcept;
// 0 where the boxes meet (overlap or one inside the other).
double box_box_distance(const OrientedBox& a, const OrientedBox& b) noexcept;

}  // namespace icub::hil
