#include "control/step_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace icub::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFar_m = 100.0;  // a target this far: the reachable set's far end that way

// The present support: one foot's widened rectangle (StepPlanInputs::outer_widen_m), or both.
SupportPolygon present_support(const StepPlanInputs& in) noexcept {
  model::FootRectangle r = in.rectangle_left_sole;
  if (in.on_ground[0] != in.on_ground[1]) r.y_max += in.outer_widen_m;
  return support_polygon(r, in.soles, in.on_ground);
}

double extent(const SupportPolygon& p, const Eigen::Vector2d& u) noexcept {
  double e = -kInf;
  for (int i = 0; i < p.size; ++i)
    e = std::max(e, u.dot(p.vertices_W[static_cast<std::size_t>(i)]));
  return e;
}

// Whether a step standing on `stance` can move the support's edge out along u (unit, world xy)
// by gain_m: the swing foot at the reachable point farthest along u.
bool step_extends_support(const StepPlanInputs& in, model::Foot stance, const SupportPolygon& now,
                          const Eigen::Vector2d& u, double gain_m) noexcept {
  const PlanarPose& X_S = in.soles[static_cast<std::size_t>(stance)];
  CapturePointInputs far;
  far.icp_W = far.cop_W = X_S.p_W + kFar_m * u;
  far.omega0 = in.omega0;
  const StepPlacement p = predicted_step_target(PlacementModel::kFlip, far,
                                                model::for_foot(in.rectangle_left_sole, stance),
                                                X_S, stance, in.limits);
  if (!p.target.valid) return false;
  const SupportPolygon after = support_polygon_of(in.rectangle_left_sole, stance, X_S,
                                                  PlanarPose{p.swing_sole_W, p.target.yaw_rad});
  return extent(after, u) >= extent(now, u) + gain_m;
}

// The step standing on stance, the ICP starting at icp0_W after the shift: its placement and
// the excess at touchdown. The LIP about a CoP held in the stance rectangle (cop_margin_m inside)
// through the swing, eq. 8 at t = 0: the CoP nearest the ICP (where the controller holds it) and
// the rectangle's four corners (the capture point is affine in the CoP, so the corners bound where
// it can be brought), the smallest excess kept: a step is possible if any CoP makes it capture.
StepPlan step_on(const StepPlanInputs& in, model::Foot stance, const Eigen::Vector2d& icp0_W,
                 double delay_s) {
  StepPlan best;
  best.stance = stance;
  best.excess_step_m = kInf;
  const auto s = static_cast<std::size_t>(stance);
  const model::FootRectangle rect = model::for_foot(in.rectangle_left_sole, stance);
  const double m = in.cop_margin_m;
  const Eigen::Vector2d icp_S = in.soles[s].to_sole(icp0_W);
  // The CoP's reach through the swing: the widened outer side (the QP's on one foot).
  model::FootRectangle cop_rect = in.rectangle_left_sole;
  cop_rect.y_max += in.outer_widen_m;
  cop_rect = model::for_foot(cop_rect, stance);
  // The nearest CoP (in the widened rectangle), the control rectangle's corners and, where the
  // swing widens it, the widened one's: the corners alone of the widened rectangle missed
  // captures the narrower one's outer corners gave (the excess is not affine in the CoP).
  const model::FootRectangle& c = cop_rect;
  std::array<Eigen::Vector2d, 9> cops_S{};
  int n = 0;
  cops_S[n++] = {std::clamp(icp_S.x(), c.x_min + m, c.x_max - m),
                 std::clamp(icp_S.y(), c.y_min + m, c.y_max - m)};
  const std::array<const model::FootRectangle*, 2> corner_rects{&rect, &cop_rect};
  for (const model::FootRectangle* r : corner_rects) {
    if (r == &cop_rect && !(in.outer_widen_m > 0.0)) break;
    cops_S[n++] = {r->x_min + m, r->y_min + m};
    cops_S[n++] = {r->x_max - m, r->y_min + m};
    cops_S[n++] = {r->x_max - m, r->y_max - m};
    cops_S[n++] = {r->x_min + m, r->y_max - m};
  }
  CapturePointInputs cp;
  cp.icp_W = icp0_W;
  cp.omega0 = in.omega0;
  cp.step_time_s = delay_s + in.step_time_s;
  for (int k = 0; k < n; ++k) {
    cp.cop_W = in.soles[s].to_world(cops_S[static_cast<std::size_t>(k)]);
    const StepPlacement placement =
        predicted_step_target(PlacementModel::kFlip, cp, rect, in.soles[s], stance, in.limits);
    if (!placement.target.valid) continue;
    const SupportPolygon after =
        support_polygon_of(in.rectangle_left_sole, stance, in.soles[s],
                           PlanarPose{placement.swing_sole_W, placement.target.yaw_rad});
    const double excess = outside_distance(after, placement.capture_point_W);
    if (excess < best.excess_step_m) {
      best.excess_step_m = excess;
      best.placement = placement;
    }
  }
  return best;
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

namespace {

// The first step standing on `stance` (on the ground), from two feet after the weight shift onto
// it; excess_step_m infinite when there is none (the shift would drive the ICP away).
StepPlan step_standing_on(const StepPlanInputs& in, model::Foot stance,
                          const StepPlan& now) noexcept {
  double shift_s = 0.0;
  Eigen::Vector2d cop_W = in.icp_W;
  Eigen::Vector2d icp0 = in.icp_W;
  double delay_s = 0.0;
  if (in.on_ground[0] && in.on_ground[1]) {
    if (!weight_shift(in, stance, shift_s, cop_W)) return now;
    icp0 = cop_W + (in.icp_W - cop_W) * std::exp(in.omega0 * shift_s);
    delay_s = in.unload_s;
  }
  StepPlan p = step_on(in, stance, icp0, delay_s);
  p.shift_s = shift_s;
  p.shift_cop_W = cop_W;
  p.excess_now_m = now.excess_now_m;
  return p;
}

// The N-step check after `first`: each next step with the other foot (feet alternate), from two
// feet min_double_support_s after the touchdown with the CoP at the support's point nearest the
// capture point, then the weight shift onto the foot that landed.
void roll_out(const StepPlanInputs& in, StepPlan& first) noexcept {
  first.excess_after_m.fill(kNaN);
  first.steps_to_capture = 0;
  first.planned_steps = 0;
  if (!std::isfinite(first.excess_step_m)) return;
  first.excess_after_m[0] = first.excess_step_m;
  first.planned_steps = 1;
  if (first.excess_step_m <= 0.0) {
    first.steps_to_capture = 1;
    return;
  }
  const int steps = std::clamp(in.max_steps, 1, kMaxPlanSteps);
  StepPlanInputs next = in;
  next.on_ground = {true, true};
  StepPlan k = first;
  for (int step = 1; step < steps; ++step) {
    next.soles[static_cast<std::size_t>(model::other(k.stance))] =
        PlanarPose{k.placement.swing_sole_W, k.placement.target.yaw_rad};
    const SupportPolygon support =
        support_polygon(next.rectangle_left_sole, next.soles, next.on_ground);
    const Eigen::Vector2d cp_W = k.placement.capture_point_W;
    Eigen::Vector2d cop_W = cp_W;
    if (!std::isfinite(outside_distance(support, cp_W, &cop_W))) return;
    next.icp_W = cop_W + (cp_W - cop_W) * std::exp(in.omega0 * in.min_double_support_s);
    StepPlan now;
    now.excess_now_m = outside_distance(support, next.icp_W);
    now.excess_step_m = kInf;
    k = step_standing_on(next, model::other(k.stance), now);
    if (!std::isfinite(k.excess_step_m)) return;
    first.excess_after_m[static_cast<std::size_t>(step)] = k.excess_step_m;
    first.planned_steps = step + 1;
    if (k.excess_step_m <= 0.0) {
      first.steps_to_capture = step + 1;
      return;
    }
  }
}

}  // namespace

StepPlan plan_step(const StepPlanInputs& in) noexcept {
  StepPlan none;
  const SupportPolygon now = present_support(in);
  Eigen::Vector2d nearest_W = in.icp_W;
  none.excess_now_m = outside_distance(now, in.icp_W, &nearest_W);
  none.excess_step_m = kInf;
  none.excess_after_m.fill(kNaN);
  if (!(in.omega0 > 0.0) || !std::isfinite(none.excess_now_m)) return none;
  // The first step that brings the capture point nearest its support (a best effort where
  // none captures), then the N-step check after it.
  StepPlan best = none;
  for (int i = 0; i < 2; ++i) {
    if (!in.on_ground[static_cast<std::size_t>(i)]) continue;
    const StepPlan p = step_standing_on(in, static_cast<model::Foot>(i), none);
    if (p.excess_step_m < best.excess_step_m) best = p;
  }
  roll_out(in, best);
  // Balancing alone over the same time: the ICP's distance from the support grows as e^{w t}.
  const bool two_feet = in.on_ground[0] && in.on_ground[1];
  const double horizon_s = best.shift_s + (two_feet ? in.unload_s : 0.0) + in.step_time_s;
  best.excess_balance_m = best.excess_now_m * std::exp(in.omega0 * horizon_s);
  const Eigen::Vector2d out_W = in.icp_W - nearest_W;
  best.step = std::isfinite(best.excess_step_m) &&
              best.excess_step_m < best.excess_balance_m - in.min_gain_m && out_W.norm() > 0.0 &&
              step_extends_support(in, best.stance, now, out_W.normalized(), in.min_gain_m);
  return best;
}

double capturable_distance_m(const StepPlanInputs& in, const Eigen::Vector2d& origin_W,
                             const Eigen::Vector2d& u_W, int steps) noexcept {
  StepPlanInputs at = in;
  at.max_steps = std::max(steps, 1);
  const SupportPolygon support = present_support(in);
  auto captured = [&](double s) {
    at.icp_W = origin_W + s * u_W;
    if (outside_distance(support, at.icp_W) <= 0.0) return true;
    if (steps <= 0) return false;
    const StepPlan p = plan_step(at);
    return p.steps_to_capture > 0 && p.steps_to_capture <= steps;
  };
  double lo = 0.0, hi = 2.0;
  if (!origin_W.allFinite() || !u_W.allFinite() || !captured(lo)) return kNaN;
  if (captured(hi)) return hi;
  while (hi - lo > 1e-4) {
    const double mid = 0.5 * (lo + hi);
    (captured(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace icub::control
