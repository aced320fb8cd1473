#include "control/step_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace icub::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The step standing on stance, the ICP starting at icp0_W after the shift: its placement and
// the excess at touchdown. The LIP about the stance CoP nearest the ICP (cop_margin_m inside),
// where the controller holds it during the swing: eq. 8 at t = 0.
StepPlan step_on(const StepPlanInputs& in, model::Foot stance, const Eigen::Vector2d& icp0_W,
                 double delay_s) {
  StepPlan p;
  p.stance = stance;
  const auto s = static_cast<std::size_t>(stance);
  const model::FootRectangle rect = model::for_foot(in.rectangle_left_sole, stance);
  const double m = in.cop_margin_m;
  const Eigen::Vector2d icp_S = in.soles[s].to_sole(icp0_W);
  CapturePointInputs cp;
  cp.icp_W = icp0_W;
  cp.cop_W = in.soles[s].to_world({std::clamp(icp_S.x(), rect.x_min + m, rect.x_max - m),
                                   std::clamp(icp_S.y(), rect.y_min + m, rect.y_max - m)});
  cp.omega0 = in.omega0;
  cp.step_time_s = delay_s + in.step_time_s;
  p.placement =
      predicted_step_target(PlacementModel::kFlip, cp, rect, in.soles[s], stance, in.limits);
  if (!p.placement.target.valid) {
    p.excess_step_m = kInf;
    return p;
  }
  const SupportPolygon after =
      support_polygon_of(in.rectangle_left_sole, stance, in.soles[s],
                         PlanarPose{p.placement.swing_sole_W, p.placement.target.yaw_rad});
  p.excess_step_m = outside_distance(after, p.placement.capture_point_W);
  return p;
}

}  // namespace

bool weight_shift(const StepPlanInputs& in, model::Foot stance, double& t_s,
                  Eigen::Vector2d& cop_W) noexcept {
  const model::Foot swing = model::other(stance);
  const PlanarPose& X_S = in.soles[static_cast<std::size_t>(stance)];
  const PlanarPose& X_Sw = in.soles[static_cast<std::size_t>(swing)];
  const model::FootRectangle r_sw = model::for_foot(in.rectangle_left_sole, swing);
  const model::FootRectangle r_s = model::for_foot(in.rectangle_left_sole, stance);
  const double m = in.cop_margin_m;
  const Eigen::Vector2d icp_sw = X_Sw.to_sole(in.icp_W);
  // The swing foot's outer edge is its y_max for the left foot, y_min for the right.
  const double y_outer = swing == model::Foot::kLeft ? r_sw.y_max - m : r_sw.y_min + m;
  cop_W = X_Sw.to_world({std::clamp(icp_sw.x(), r_sw.x_min + m, r_sw.x_max - m), y_outer});
  // zeta: the stance frame's lateral coordinate toward the stance foot's outer side.
  const double side = model::outer_side(stance);
  const double zeta_icp = side * X_S.to_sole(in.icp_W).y();
  const double zeta_cop = side * X_S.to_sole(cop_W).y();
  const double zeta_in = std::min(side * r_s.y_min, side * r_s.y_max);
  if (zeta_icp >= zeta_in) {
    t_s = 0.0;
    return true;
  }
  if (!(zeta_icp > zeta_cop) || !(in.omega0 > 0.0)) return false;
  t_s =
      std::min(std::log((zeta_in - zeta_cop) / (zeta_icp - zeta_cop)) / in.omega0, in.max_shift_s);
  return true;
}

StepPlan plan_step(const StepPlanInputs& in) noexcept {
  StepPlan best;
  const SupportPolygon now = support_polygon(in.rectangle_left_sole, in.soles, in.on_ground);
  best.excess_now_m = outside_distance(now, in.icp_W);
  best.excess_step_m = kInf;
  if (!(in.omega0 > 0.0) || !std::isfinite(best.excess_now_m)) return best;
  const bool two_feet = in.on_ground[0] && in.on_ground[1];
  for (int i = 0; i < 2; ++i) {
    const auto stance = static_cast<model::Foot>(i);
    if (!in.on_ground[static_cast<std::size_t>(i)]) continue;
    double shift_s = 0.0;
    Eigen::Vector2d cop_W = in.icp_W;
    Eigen::Vector2d icp0 = in.icp_W;
    double delay_s = 0.0;
    if (two_feet) {
      if (!weight_shift(in, stance, shift_s, cop_W)) continue;
      icp0 = cop_W + (in.icp_W - cop_W) * std::exp(in.omega0 * shift_s);
      delay_s = in.unload_s;
    }
    StepPlan p = step_on(in, stance, icp0, delay_s);
    p.shift_s = shift_s;
    p.shift_cop_W = cop_W;
    p.excess_now_m = best.excess_now_m;
    if (p.excess_step_m < best.excess_step_m) best = p;
  }
  // Balancing alone over the same time: the ICP's distance from the support grows as e^{w t}.
  const double horizon_s = best.shift_s + (two_feet ? in.unload_s : 0.0) + in.step_time_s;
  best.excess_balance_m = best.excess_now_m * std::exp(in.omega0 * horizon_s);
  best.step = std::isfinite(best.excess_step_m) &&
              best.excess_step_m < best.excess_balance_m - in.min_gain_m;
  return best;
}

}  // namespace icub::control
