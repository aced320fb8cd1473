#include "control/step_trigger.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace icub::control {
namespace {

constexpr double kCentreTolerance_m = 1e-12;  // ICP this close to x_foot: ray along the sole's +x

bool rectangle_valid(const model::FootRectangle& r) noexcept {
  return std::isfinite(r.x_min) && std::isfinite(r.x_max) && std::isfinite(r.y_min) &&
         std::isfinite(r.y_max) && r.x_max > r.x_min && r.y_max > r.y_min;
}

}  // namespace

SupportGeometry support_geometry(const model::FootRectangle& rectangle_sole,
                                 const PlanarPose& X_WSole, const Eigen::Vector2d& icp_W) noexcept {
  SupportGeometry g;
  if (!rectangle_valid(rectangle_sole) || !X_WSole.finite() || !icp_W.allFinite()) return g;

  // In the sole frame: the rectangle's centre and half extents, the ICP relative to the centre.
  const Eigen::Vector2d centre_sole(0.5 * (rectangle_sole.x_min + rectangle_sole.x_max),
                                    0.5 * (rectangle_sole.y_min + rectangle_sole.y_max));
  const double half_x = 0.5 * (rectangle_sole.x_max - rectangle_sole.x_min);
  const double half_y = 0.5 * (rectangle_sole.y_max - rectangle_sole.y_min);
  const Eigen::Vector2d d_sole = X_WSole.to_sole(icp_W) - centre_sole;
  const double distance = d_sole.norm();
  if (!std::isfinite(distance)) return g;  // overflow of a huge but finite ICP

  // The ray's unit direction; on the centre, the sole's +x axis (the ratio is 0 either way).
  const Eigen::Vector2d u =
      distance > kCentreTolerance_m ? Eigen::Vector2d(d_sole / distance) : Eigen::Vector2d(1, 0);
  // Distance along u to the contour: the nearer of the two slabs |x| <= half_x, |y| <= half_y.
  const double inf = std::numeric_limits<double>::infinity();
  const double to_x = std::abs(u.x()) > 0.0 ? half_x / std::abs(u.x()) : inf;
  const double to_y = std::abs(u.y()) > 0.0 ? half_y / std::abs(u.y()) : inf;
  const double edge = std::min(to_x, to_y);

  g.valid = true;
  g.foot_centre_W = X_WSole.to_world(centre_sole);
  g.edge_W = X_WSole.to_world(centre_sole + edge * u);
  g.icp_distance_m = distance;
  g.edge_distance_m = edge;
  g.distance_ratio = distance / edge;
  g.excess_m = distance - edge;
  return g;
}

StepTrigger::StepTrigger(const StepTriggerConfig& config) : config_(config) {
  // Named as the configuration files do (a controller's trigger).
  config::check_fields("controller.step.trigger", config);
}

void StepTrigger::reset() noexcept {
  geometry_ = SupportGeometry{};
  stepping_ = false;
  fired_ = false;
  ticks_above_ = 0;
}

bool StepTrigger::update(const model::FootRectangle& rectangle_sole, const PlanarPose& X_WSole,
                         const Eigen::Vector2d& icp_W) noexcept {
  geometry_ = support_geometry(rectangle_sole, X_WSole, icp_W);
  return debounce();
}

bool StepTrigger::update(double excess_m) noexcept {
  geometry_ = SupportGeometry{};
  geometry_.valid = std::isfinite(excess_m);
  geometry_.excess_m = excess_m;
  return debounce();
}

bool StepTrigger::debounce() noexcept {
  fired_ = false;
  if (!geometry_.valid) {
    stepping_ = false;
    ticks_above_ = 0;
    return false;
  }
  // Debounce the rise: min_ticks consecutive ticks above the margin.
  if (geometry_.excess_m > config_.margin_m) {
    if (ticks_above_ < config_.min_ticks) ++ticks_above_;
  } else {
    ticks_above_ = 0;
  }
  if (!stepping_) {
    if (ticks_above_ >= config_.min_ticks) {
      stepping_ = true;
      fired_ = true;
    }
  } else if (geometry_.excess_m < config_.margin_m - config_.hysteresis_m) {
    // Hysteresis on the fall.
    stepping_ = false;
  }
  return stepping_;
}

}  // namespace icub::control
