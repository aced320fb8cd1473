#include "hil/experiments/segment_distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace icub::hil {
namespace {

using model::Vec3;

// Squared lengths below this (m^2) are points: a segment of 1 nm.
constexpr double kPointLength2 = 1e-18;

double clamp01(double x) noexcept { return std::clamp(x, 0.0, 1.0); }

// The squared distance from p (box coordinates) to the box [-h, h].
double squared_outside(const Vec3& p, const Vec3& h) noexcept {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(std::abs(p[i]) - h[i], 0.0);
    d2 += g * g;
  }
  return d2;
}

// The box's 12 edges, in the frame its pose is given in.
std::array<Segment, 12> box_edges(const OrientedBox& box) noexcept {
  std::array<Vec3, 8> v;
  for (int c = 0; c < 8; ++c) {
    const Vec3 local((c & 1) ? box.half_size.x() : -box.half_size.x(),
                     (c & 2) ? box.half_size.y() : -box.half_size.y(),
                     (c & 4) ? box.half_size.z() : -box.half_size.z());
    v[static_cast<std::size_t>(c)] = box.pose.act(local);
  }
  std::array<Segment, 12> e;
  std::size_t k = 0;
  for (int c = 0; c < 8; ++c) {
    for (int bit = 1; bit < 8; bit <<= 1) {
      if ((c & bit) == 0)
        e[k++] = {v[static_cast<std::size_t>(c)], v[static_cast<std::size_t>(c | bit)]};
    }
  }
  return e;
}

}  // namespace

// Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9): the
// unconstrained nearest pair of the lines, clamped to the first segment, the second's parameter
// from it, clamped, and the first's again.
SegmentsNearest segment_segment_nearest(const Segment& sa, const Segment& sb) noexcept {
  const Vec3 d1 = sa.b - sa.a, d2 = sb.b - sb.a, r = sa.a - sb.a;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  SegmentsNearest n;
  if (a <= kPointLength2 && e <= kPointLength2) {
    n.s = n.t = 0.0;
  } else if (a <= kPointLength2) {
    n.s = 0.0;
    n.t = clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kPointLength2) {
      n.t = 0.0;
      n.s = clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;  // >= 0; 0 for parallel segments (any s will do)
      n.s = denom > kPointLength2 * kPointLength2 ? clamp01((b * f - c * e) / denom) : 0.0;
      n.t = (b * n.s + f) / e;
      if (n.t < 0.0) {
        n.t = 0.0;
        n.s = clamp01(-c / a);
      } else if (n.t > 1.0) {
        n.t = 1.0;
        n.s = clamp01((b - c) / a);
      }
    }
  }
  n.distance_m = ((sa.a + n.s * d1) - (sb.a + n.t * d2)).norm();
  return n;
}

double point_box_distance(const Vec3& p, const OrientedBox& box) noexcept {
  return std::sqrt(squared_outside(box.pose.R.transpose() * (p - box.pose.p), box.half_size));
}

// In the box's coordinates p(t) = p0 + t d. Each coordinate passes the box's faces at most twice,
// so [0, 1] splits into at most 7 pieces on each of which every coordinate stays on one side of
// its slab (below, inside, above): there the squared distance is a quadratic in t, whose least
// value on the piece is at its vertex or an end.
double segment_box_distance(const Segment& s, const OrientedBox& box, double* t_nearest) noexcept {
  const Vec3 p0 = box.pose.R.transpose() * (s.a - box.pose.p);
  const Vec3 d = box.pose.R.transpose() * (s.b - s.a);
  const Vec3& h = box.half_size;
  std::array<double, 8> cuts;  // the unused ones at 1: empty pieces
  cuts.fill(1.0);
  std::size_t n = 0;
  cuts[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (const double face : {-h[i], h[i]}) {
      const double t = (face - p0[i]) / d[i];
      if (t > 0.0 && t < 1.0) cuts[n++] = t;
    }
  }
  std::sort(cuts.begin(), cuts.end());
  double best2 = squared_outside(p0, h), best_t = 0.0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double t0 = cuts[k], t1 = cuts[k + 1];
    const Vec3 mid = p0 + 0.5 * (t0 + t1) * d;
    double qa = 0.0, qb = 0.0;  // the squared distance's t^2 and t coefficients on the piece
    for (int i = 0; i < 3; ++i) {
      if (std::abs(mid[i]) <= h[i]) continue;
      const double off = p0[i] - std::copysign(h[i], mid[i]);
      qa += d[i] * d[i];
      qb += 2.0 * off * d[i];
    }
    for (const double t : {t0, t1, qa > 0.0 ? std::clamp(-qb / (2.0 * qa), t0, t1) : t0}) {
      const double d2 = squared_outside(p0 + t * d, h);
      if (d2 < best2) {
        best2 = d2;
        best_t = t;
      }
    }
  }
  if (t_nearest != nullptr) *t_nearest = best_t;
  return std::sqrt(best2);
}

// Two boxes meet when an edge of one meets the other or one holds the other (then it holds its
// centre); apart, some nearest pair has a point on an edge of one of them.
double box_box_distance(const OrientedBox& a, const OrientedBox& b) noexcept {
  if (point_box_distance(a.pose.p, b) == 0.0 || point_box_distance(b.pose.p, a) == 0.0) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& e : box_edges(a)) best = std::min(best, segment_box_distance(e, b));
  for (const Segment& e : box_edges(b)) best = std::min(best, segment_box_distance(e, a));
  return best;
}

}  // namespace icub::hil
