// The clearance check's distances (hil/experiments/segment_distance.hpp) against hand values:
// segments crossing, parallel, collinear, end to middle, a point; a point, a segment and a box
// against a rotated box, face, edge and corner nearest; boxes apart, touching, overlapping, one
// inside the other, one turned. Random shapes: never above a dense sampling's minimum and
// within its spacing of it.
#include "hil/experiments/segment_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace icub::hil {
namespace {

using model::Mat3;
using model::Se3;
using model::Vec3;

constexpr double kTol = 1e-12;

Mat3 rot_z(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

OrientedBox cube(const Vec3& centre, double half = 0.5, const Mat3& R = Mat3::Identity()) {
  return {Se3{R, centre}, Vec3::Constant(half)};
}

TEST(SegmentDistance, SegmentsCrossingAtRightAnglesOneAboveTheOther) {
  const SegmentsNearest n =
      segment_segment_nearest({Vec3(-1, 0, 0), Vec3(1, 0, 0)}, {Vec3(0, -1, 1), Vec3(0, 1, 1)});
  EXPECT_NEAR(n.distance_m, 1.0, kTol);
  EXPECT_NEAR(n.s, 0.5, kTol);
  EXPECT_NEAR(n.t, 0.5, kTol);
}

TEST(SegmentDistance, ParallelCollinearEndToMiddleAndAPoint) {
  // Parallel and overlapping along x: the lines' distance.
  EXPECT_NEAR(
      segment_segment_distance({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {Vec3(0.5, 2, 0), Vec3(1.5, 2, 0)}),
      2.0, kTol);
  // Collinear with a gap: end to end.
  const SegmentsNearest c =
      segment_segment_nearest({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {Vec3(3, 0, 0), Vec3(4, 0, 0)});
  EXPECT_NEAR(c.distance_m, 2.0, kTol);
  EXPECT_NEAR(c.s, 1.0, kTol);
  EXPECT_NEAR(c.t, 0.0, kTol);
  // The first's upper end to the middle of the second, which passes 1 m beside and above it.
  const SegmentsNearest e =
      segment_segment_nearest({Vec3(0, 0, 0), Vec3(0, 0, 1)}, {Vec3(1, -1, 2), Vec3(1, 1, 2)});
  EXPECT_NEAR(e.distance_m, std::sqrt(2.0), kTol);
  EXPECT_NEAR(e.s, 1.0, kTol);
  EXPECT_NEAR(e.t, 0.5, kTol);
  // A point (zero-length segment) over the middle of a segment, and the other way round.
  EXPECT_NEAR(
      segment_segment_distance({Vec3(1, 1, 1), Vec3(1, 1, 1)}, {Vec3(0, 0, 0), Vec3(2, 0, 0)}),
      std::sqrt(2.0), kTol);
  EXPECT_NEAR(
      segment_segment_distance({Vec3(0, 0, 0), Vec3(2, 0, 0)}, {Vec3(1, 1, 1), Vec3(1, 1, 1)}),
      std::sqrt(2.0), kTol);
}

TEST(SegmentDistance, PointToARotatedBoxFaceAndCorner) {
  // Turned 90 deg about z: the box's x axis is world y.
  const OrientedBox box{Se3{rot_z(std::numbers::pi / 2), Vec3(1, 2, 3)}, Vec3(0.5, 0.2, 0.1)};
  EXPECT_NEAR(point_box_distance(Vec3(1, 3, 3), box), 0.5, kTol);  // 1 m along the box's x
  // Box coordinates (0.8, 0.5, 0.5): 0.3, 0.3 and 0.4 outside.
  const Vec3 corner = box.pose.act(Vec3(0.8, 0.5, 0.5));
  EXPECT_NEAR(point_box_distance(corner, box), std::sqrt(0.34), kTol);
  EXPECT_EQ(point_box_distance(box.pose.act(Vec3(0.4, -0.1, 0.05)), box), 0.0);
}

TEST(SegmentDistance, SegmentToBoxThroughOverAFaceBesideAnEdgeAndFromItsEnd) {
  const OrientedBox box = cube(Vec3::Zero());
  EXPECT_EQ(segment_box_distance({Vec3(-2, 0.1, 0.2), Vec3(2, -0.1, 0.3)}, box), 0.0);
  // Parallel to the top face, 0.6 above the centre.
  EXPECT_NEAR(segment_box_distance({Vec3(-2, 0, 0.6), Vec3(2, 0, 0.6)}, box), 0.1, kTol);
  // The line x + y = 2 passes the edge x = y = 0.5 at 1/sqrt(2), at the segment's middle.
  double t = -1.0;
  EXPECT_NEAR(segment_box_distance({Vec3(2, 0, 0), Vec3(0, 2, 0)}, box, &t), std::sqrt(0.5), kTol);
  EXPECT_NEAR(t, 0.5, 1e-9);
  // Pointing away from a face: its nearer end.
  EXPECT_NEAR(segment_box_distance({Vec3(1, 0, 0), Vec3(3, 0, 0)}, box, &t), 0.5, kTol);
  EXPECT_EQ(t, 0.0);
  // The same in a turned and moved box.
  const Se3 X{rot_z(0.7) * Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix(),
              Vec3(1, -2, 0.5)};
  const OrientedBox moved{X, box.half_size};
  EXPECT_NEAR(segment_box_distance({X.act(Vec3(2, 0, 0)), X.act(Vec3(0, 2, 0))}, moved),
              std::sqrt(0.5), 1e-12);
}

TEST(SegmentDistance, BoxesFaceEdgeCornerTouchingOverlappingInsideAndTurned) {
  const OrientedBox a = cube(Vec3::Zero());
  EXPECT_NEAR(box_box_distance(a, cube(Vec3(2, 0, 0))), 1.0, kTol);             // faces
  EXPECT_NEAR(box_box_distance(a, cube(Vec3(2, 2, 0))), std::sqrt(2.0), kTol);  // edges
  EXPECT_NEAR(box_box_distance(a, cube(Vec3(2, 2, 2))), std::sqrt(3.0), kTol);  // corners
  EXPECT_NEAR(box_box_distance(a, cube(Vec3(1, 0.3, -0.2))), 0.0, kTol);        // touching
  EXPECT_EQ(box_box_distance(a, cube(Vec3(0.5, 0.2, 0))), 0.0);                 // overlap
  EXPECT_EQ(box_box_distance(a, cube(Vec3(0.1, 0, 0), 0.1)), 0.0);              // inside
  EXPECT_EQ(box_box_distance(cube(Vec3(0.1, 0, 0), 0.1), a), 0.0);
  // Turned 45 deg about z at x = 2: its corner at x = 2 - 0.5 sqrt(2) faces a's side x = 0.5.
  EXPECT_NEAR(box_box_distance(a, cube(Vec3(2, 0, 0), 0.5, rot_z(std::numbers::pi / 4))),
              1.5 - 0.5 * std::sqrt(2.0), kTol);
  // Two thin flat boxes side by side (feet): the gap between their long sides.
  const OrientedBox left{Se3{Mat3::Identity(), Vec3(0.026, 0.005, -0.01)}, Vec3(0.08, 0.036, 5e-4)};
  const OrientedBox right{Se3{Mat3::Identity(), Vec3(0.076, -0.105, -0.01)},
                          Vec3(0.08, 0.036, 5e-4)};
  EXPECT_NEAR(box_box_distance(left, right), (0.005 - 0.036) - (-0.105 + 0.036), kTol);
}

// Points spread over a segment, and over a box's surface (n per edge of each face's grid).
std::vector<Vec3> sample(const Segment& s, int n) {
  std::vector<Vec3> p;
  for (int i = 0; i <= n; ++i) p.push_back(s.a + (s.b - s.a) * (static_cast<double>(i) / n));
  return p;
}

std::vector<Vec3> sample(const OrientedBox& b, int n) {
  std::vector<Vec3> p;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double side : {-1.0, 1.0}) {
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          Vec3 u;
          u[axis] = side;
          u[(axis + 1) % 3] = -1.0 + 2.0 * i / n;
          u[(axis + 2) % 3] = -1.0 + 2.0 * j / n;
          p.push_back(b.pose.act(u.cwiseProduct(b.half_size)));
        }
      }
    }
  }
  return p;
}

TEST(SegmentDistance, RandomShapesAgreeWithADenseSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), h(0.05, 0.6);
  auto point = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  auto box = [&] {
    Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
    q.normalize();
    return OrientedBox{Se3{q.toRotationMatrix(), 1.5 * point()}, Vec3(h(rng), h(rng), h(rng))};
  };
  for (int trial = 0; trial < 40; ++trial) {
    const Segment s1{point(), point()}, s2{point(), point()};
    const OrientedBox b1 = box(), b2 = box();
    double seg_seg = std::numeric_limits<double>::infinity(), seg_box = seg_seg, box_box = seg_seg;
    const std::vector<Vec3> p1 = sample(s1, 400), p2 = sample(s2, 400);
    for (const Vec3& p : p1) {
      for (const Vec3& q : p2) seg_seg = std::min(seg_seg, (p - q).norm());
      seg_box = std::min(seg_box, point_box_distance(p, b1));
    }
    for (const Vec3& p : sample(b2, 60)) box_box = std::min(box_box, point_box_distance(p, b1));
    const double exact_ss = segment_segment_distance(s1, s2);
    EXPECT_LE(exact_ss, seg_seg + kTol) << trial;
    EXPECT_GE(exact_ss, seg_seg - 0.01) << trial;  // 2 mm sample spacing on 2 m at most
    const double exact_sb = segment_box_distance(s1, b1);
    EXPECT_LE(exact_sb, seg_box + kTol) << trial;
    EXPECT_GE(exact_sb, seg_box - 0.005) << trial;
    EXPECT_NEAR(segment_segment_distance(s2, s1), exact_ss, kTol);
    const double exact_bb = box_box_distance(b1, b2);
    EXPECT_NEAR(box_box_distance(b2, b1), exact_bb, kTol) << trial;
    // They meet: b2's surface inside b1, or b1 inside b2.
    if (box_box == 0.0 || point_box_distance(b1.pose.p, b2) == 0.0) continue;
    EXPECT_LE(exact_bb, box_box + kTol) << trial;
    EXPECT_GE(exact_bb, box_box - 0.03) << trial;  // 2 cm sample spacing at most
  }
}

}  // namespace
}  // namespace icub::hil
