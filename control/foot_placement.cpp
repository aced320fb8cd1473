#include "control/foot_placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace icub::control {
namespace {

constexpr double kTolerance_m = 1e-9;  // on a constraint's boundary / inside it, m

struct Region {
  double r_min = 0.0, r_max = 0.0, y_min = 0.0;
  double x_min = -1e9, x_max = 1e9;  // the reach along the stance x axis
  bool half_plane = true;

  // q in the swing-side frame: stance frame with y pointing to the swing foot's side.
  bool contains(const Eigen::Vector2d& q) const noexcept {
    const double r = q.norm();
    return r <= r_max + kTolerance_m && r >= r_min - kTolerance_m &&
           (!half_plane || q.y() >= y_min - kTolerance_m) && q.x() <= x_max + kTolerance_m &&
           q.x() >= x_min - kTolerance_m;
  }
};

bool limits_valid(const StepLimits& l) noexcept {
  const double r_min = std::max(l.min_step_length_m, l.min_feet_distance_m);
  return std::isfinite(l.max_step_length_m) && std::isfinite(l.min_step_length_m) &&
         std::isfinite(l.min_feet_distance_m) && std::isfinite(l.min_lateral_offset_m) &&
         l.min_step_length_m >= 0.0 && l.min_feet_distance_m >= 0.0 &&
         r_min <= l.max_step_length_m && l.max_step_length_m > 0.0 &&
         (l.allow_crossing || l.min_lateral_offset_m <= l.max_step_length_m) &&
         std::isfinite(l.max_forward_m) && std::isfinite(l.max_backward_m) &&
         l.max_forward_m > 0.0 && l.max_backward_m > 0.0;
}

// The point of the region nearest to q: q itself, or one on its boundary, which is made of arcs
// of the two circles and a segment of the line y = y_min. The nearest point of an arc is the
// radial projection or an end of the arc (a line-circle intersection); that of the segment is the
// perpendicular foot or an end (the same intersections). The nearest admissible candidate wins.
Eigen::Vector2d nearest_in(const Region& region, const Eigen::Vector2d& q) noexcept {
  if (region.contains(q)) return q;
  // On the stance point every direction is as near: straight toward the swing foot's side.
  const double r = q.norm();
  if (!(r > kTolerance_m)) {
    return {0.0, region.half_plane ? std::max(region.r_min, region.y_min) : region.r_min};
  }
  std::array<Eigen::Vector2d, 24> candidates;
  int n = 0;
  const Eigen::Vector2d u = q / r;
  candidates[n++] = region.r_max * u;
  candidates[n++] = region.r_min * u;
  candidates[n++] = Eigen::Vector2d(0.0, region.r_max);  // admissible whenever the region is
  if (region.half_plane) {
    candidates[n++] = Eigen::Vector2d(q.x(), region.y_min);
    for (const double radius : {region.r_min, region.r_max}) {
      if (radius < std::abs(region.y_min)) continue;
      const double x = std::sqrt(radius * radius - region.y_min * region.y_min);
      candidates[n++] = Eigen::Vector2d(x, region.y_min);
      candidates[n++] = Eigen::Vector2d(-x, region.y_min);
    }
  }
  // The reach lines x = x_min, x_max: the perpendicular foot, and their intersections with the
  // circles and with the crossing line.
  for (const double x : {region.x_min, region.x_max}) {
    candidates[n++] = Eigen::Vector2d(x, q.y());
    if (region.half_plane) candidates[n++] = Eigen::Vector2d(x, region.y_min);
    for (const double radius : {region.r_min, region.r_max}) {
      if (radius < std::abs(x)) continue;
      const double y = std::sqrt(radius * radius - x * x);
      candidates[n++] = Eigen::Vector2d(x, y);
      candidates[n++] = Eigen::Vector2d(x, -y);
    }
  }
  Eigen::Vector2d best = candidates[2];
  double best_distance = (best - q).squaredNorm();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& c = candidates[static_cast<std::size_t>(k)];
    const double d = (c - q).squaredNorm();
    if (d < best_distance && region.contains(c)) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace

StepTarget clamp_step_target(const Eigen::Vector2d& target_W, const PlanarPose& X_WStance,
                             model::Foot stance_foot, const StepLimits& limits) noexcept {
  StepTarget out;
  out.yaw_rad = X_WStance.yaw_rad;
  const bool pose_ok = X_WStance.finite();
  const bool limits_ok = limits_valid(limits);
  // The swing foot's side in the stance frame: -y for a left stance foot, +y for a right one.
  const double side = stance_foot == model::Foot::kLeft ? -1.0 : 1.0;
  Region region;
  region.r_min = std::max(limits.min_step_length_m, limits.min_feet_distance_m);
  region.r_max = limits.max_step_length_m;
  region.y_min = limits.min_lateral_offset_m;
  region.half_plane = !limits.allow_crossing;
  region.x_min = -limits.max_backward_m;
  region.x_max = limits.max_forward_m;

  if (!pose_ok || !limits_ok || !target_W.allFinite()) {
    // Fallback: beside the stance foot, at the smallest admissible lateral distance.
    if (pose_ok && limits_ok) {
      const double lateral =
          region.half_plane ? std::max(region.r_min, region.y_min) : region.r_min;
      out.p_stance = Eigen::Vector2d(0.0, side * lateral);
      out.p_W = X_WStance.to_world(out.p_stance);
    } else {
      out.p_W = X_WStance.p_W;
    }
    return out;
  }

  const Eigen::Vector2d s = X_WStance.to_sole(target_W);
  const Eigen::Vector2d q(s.x(), side * s.y());
  const Eigen::Vector2d q_clamped = nearest_in(region, q);
  out.valid = true;
  out.clamped = !region.contains(q);
  if (out.clamped) {
    const double r = q_clamped.norm();
    out.max_length_active = r >= region.r_max - kTolerance_m;
    out.min_distance_active = r <= region.r_min + kTolerance_m;
    out.crossing_active = region.half_plane && q_clamped.y() <= region.y_min + kTolerance_m;
    out.reach_active = q_clamped.x() >= region.x_max - kTolerance_m ||
                       q_clamped.x() <= region.x_min + kTolerance_m;
    out.p_stance = Eigen::Vector2d(q_clamped.x(), side * q_clamped.y());
    out.p_W = X_WStance.to_world(out.p_stance);
  } else {
    out.p_stance = s;
    out.p_W = target_W;
  }
  return out;
}

StepPlacement predicted_step_target(PlacementModel model, const CapturePointInputs& in,
                                    const model::FootRectangle& rectangle_sole,
                                    const PlanarPose& X_WStanceSole, model::Foot stance_foot,
                                    const StepLimits& limits) noexcept {
  StepPlacement out;
  const Eigen::Vector2d x_foot = foot_centre_W(rectangle_sole, X_WStanceSole);
  const double step_time = std::max(in.step_time_s, 0.0);
  const double remaining = step_time - std::clamp(in.elapsed_s, 0.0, step_time);
  out.capture_point_W =
      model == PlacementModel::kLip
          ? lip_capture_point_at(in.icp_W, x_foot, in.omega0, remaining)
          : flip_capture_point_at(in.icp_W, in.cop_W, in.omega0, in.step_time_s, in.elapsed_s);
  // Clamp the centre about the stance centre (same heading), then back to the sole origin.
  out.target = clamp_step_target(out.capture_point_W, PlanarPose{x_foot, X_WStanceSole.yaw_rad},
                                 stance_foot, limits);
  const Eigen::Vector2d swing_centre_sole(0.5 * (rectangle_sole.x_min + rectangle_sole.x_max),
                                          -0.5 * (rectangle_sole.y_min + rectangle_sole.y_max));
  const PlanarPose at_target{out.target.p_W, out.target.yaw_rad};
  out.swing_sole_W = at_target.to_world(-swing_centre_sole);
  return out;
}

}  // namespace icub::control
