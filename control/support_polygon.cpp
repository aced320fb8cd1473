#include "control/support_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace icub::control {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

void add_corners(const model::FootRectangle& r, const PlanarPose& X_WSole,
                 std::array<Eigen::Vector2d, SupportPolygon::kMaxVertices>& points, int& n) {
  for (int c = 0; c < 4; ++c) {
    points[static_cast<std::size_t>(n++)] =
        X_WSole.to_world({(c & 1) ? r.x_max : r.x_min, (c & 2) ? r.y_max : r.y_min});
  }
}

// Andrew's monotone chain over at most eight points: counter-clockwise, collinear points dropped.
SupportPolygon hull(std::array<Eigen::Vector2d, SupportPolygon::kMaxVertices> points, int n) {
  SupportPolygon out;
  for (int i = 0; i < n; ++i) {
    if (!points[static_cast<std::size_t>(i)].allFinite()) return out;
  }
  std::sort(points.begin(), points.begin() + n,
            [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
              return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
            });
  std::array<Eigen::Vector2d, 2 * SupportPolygon::kMaxVertices> h;
  int k = 0;
  for (int i = 0; i < n; ++i) {  // lower chain
    const Eigen::Vector2d& p = points[static_cast<std::size_t>(i)];
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0.0) --k;
    h[static_cast<std::size_t>(k++)] = p;
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {  // upper chain
    const Eigen::Vector2d& p = points[static_cast<std::size_t>(i)];
    while (k >= lower && cross(h[k - 2], h[k - 1], p) <= 0.0) --k;
    h[static_cast<std::size_t>(k++)] = p;
  }
  out.size = std::min(k - 1, SupportPolygon::kMaxVertices);
  for (int i = 0; i < out.size; ++i) out.vertices_W[i] = h[static_cast<std::size_t>(i)];
  return out;
}

}  // namespace

SupportPolygon support_polygon(const model::FootRectangle& rectangle_left_sole,
                               const std::array<PlanarPose, 2>& soles,
                               const std::array<bool, 2>& on_ground) noexcept {
  std::array<Eigen::Vector2d, SupportPolygon::kMaxVertices> points;
  int n = 0;
  for (int i = 0; i < 2; ++i) {
    if (!on_ground[static_cast<std::size_t>(i)]) continue;
    add_corners(model::for_foot(rectangle_left_sole, static_cast<model::Foot>(i)),
                soles[static_cast<std::size_t>(i)], points, n);
  }
  return n == 0 ? SupportPolygon{} : hull(points, n);
}

SupportPolygon support_polygon_of(const model::FootRectangle& rectangle_left_sole,
                                  model::Foot stance, const PlanarPose& X_WStance,
                                  const PlanarPose& X_WSwing) noexcept {
  std::array<Eigen::Vector2d, SupportPolygon::kMaxVertices> points;
  int n = 0;
  add_corners(model::for_foot(rectangle_left_sole, stance), X_WStance, points, n);
  add_corners(model::for_foot(rectangle_left_sole, model::other(stance)), X_WSwing, points, n);
  return hull(points, n);
}

double outside_distance(const SupportPolygon& polygon, const Eigen::Vector2d& p_W,
                        Eigen::Vector2d* nearest_W) noexcept {
  if (polygon.size < 3 || !p_W.allFinite()) return std::numeric_limits<double>::infinity();
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_point = polygon.vertices_W[0];
  for (int i = 0; i < polygon.size; ++i) {
    const Eigen::Vector2d& a = polygon.vertices_W[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = polygon.vertices_W[static_cast<std::size_t>((i + 1) % polygon.size)];
    if (cross(a, b, p_W) < 0.0) inside = false;  // right of a counter-clockwise edge
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((p_W - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + s * ab;
    const double d = (p_W - q).norm();
    if (d < best) {
      best = d;
      best_point = q;
    }
  }
  if (nearest_W != nullptr) *nearest_W = best_point;
  return inside ? -best : best;
}

}  // namespace icub::control
