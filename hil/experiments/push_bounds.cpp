#include "hil/experiments/push_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/foot_placement.hpp"
#include "control/step_plan.hpp"
#include "control/support_polygon.hpp"
#include "hil/sil/sim_truth.hpp"
#include "model/kinematics.hpp"

namespace icub::hil {
namespace {

constexpr double kFar_m = 100.0;  // a step target this far along d: the reachable set's far end

// On one foot: the CoP's reach from the one-foot CoM target along d inside the stance foot's
// control rectangle on one foot (its outer side widened), in the stance sole's frame.
double reach_one_foot(const control::ControllerConfig& c, const BoundsSupport& s,
                      const Eigen::Vector2d& d) noexcept {
  const model::FootRectangle rect = model::for_foot(control::one_foot_rectangle(c), s.stance);
  const Eigen::Vector2d d_L =
      (s.R_WStance.transpose() * model::Vec3(d.x(), d.y(), 0.0)).head<2>().normalized();
  const Eigen::Vector2d o(c.sequence.com_target_x_m,
                          model::outer_side(s.stance) * c.sequence.com_target_y_m);
  double r = std::numeric_limits<double>::infinity();
  if (d_L.x() > 1e-12) r = std::min(r, (rect.x_max - o.x()) / d_L.x());
  if (d_L.x() < -1e-12) r = std::min(r, (rect.x_min - o.x()) / d_L.x());
  if (d_L.y() > 1e-12) r = std::min(r, (rect.y_max - o.y()) / d_L.y());
  if (d_L.y() < -1e-12) r = std::min(r, (rect.y_min - o.y()) / d_L.y());
  return r;
}

// On two feet: the reach from the CoM target along d inside the hull of both rectangles
// (counter-clockwise: an edge's outward normal is its direction turned clockwise).
double reach_two_feet(const control::ControllerConfig& c, const BoundsSupport& s,
                      const Eigen::Vector2d& d) noexcept {
  const control::SupportPolygon hull =
      control::support_polygon(c.contact.cop_rectangle, s.soles, {true, true});
  double r = std::numeric_limits<double>::infinity();
  for (int i = 0; i < hull.size; ++i) {
    const Eigen::Vector2d& a = hull.vertices_W[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = hull.vertices_W[static_cast<std::size_t>((i + 1) % hull.size)];
    const Eigen::Vector2d n(b.y() - a.y(), a.x() - b.x());
    const double nd = n.dot(d);
    if (nd > 1e-12) r = std::min(r, n.dot(a - s.com_target_W) / nd);
  }
  return std::isfinite(r) ? std::max(r, 0.0) : 0.0;
}

Eigen::Vector2d centre_W(const control::ControllerConfig& c, const BoundsSupport& s,
                         model::Foot f) noexcept {
  return control::foot_centre_W(model::for_foot(c.contact.cop_rectangle, f),
                                s.soles[static_cast<std::size_t>(f)]);
}

// Two steps from stance, the other foot first, each to the reachable point farthest along d
// about the foot that landed last: the gains D_1, D_2 beyond the projection `farthest`.
std::array<double, 2> gains(const control::ControllerConfig& c, const BoundsSupport& s,
                            model::Foot stance, const Eigen::Vector2d& d,
                            double farthest) noexcept {
  std::array<double, 2> D{};
  model::Foot standing = stance;
  control::PlanarPose at{centre_W(c, s, stance), s.soles[static_cast<std::size_t>(stance)].yaw_rad};
  for (double& gain : D) {
    const control::StepTarget t =
        control::clamp_step_target(at.p_W + kFar_m * d, at, standing, c.step.limits);
    if (!t.valid) break;
    const double along = t.p_W.dot(d);
    gain = std::max(0.0, along - farthest);
    farthest = std::max(farthest, along);
    at = control::PlanarPose{t.p_W, t.yaw_rad};
    standing = model::other(standing);
  }
  return D;
}

}  // namespace

PushBounds push_bounds(const control::ControllerConfig& c, const BoundsSupport& s, double mass_kg,
                       double omega0, std::array<double, 2> direction) noexcept {
  PushBounds b;
  const double n = std::hypot(direction[0], direction[1]);
  const Eigen::Vector2d d(direction[0] / n, direction[1] / n);
  const control::StepConfig& sc = c.step;
  b.step_time_s = sc.adaptive_step_time ? sc.min_step_time_s : sc.swing.step_time_s;
  b.r_max_m = s.two_feet ? reach_two_feet(c, s, d) : reach_one_foot(c, s, d);
  b.j0_Ns = control::j0_balance_bound(mass_kg, omega0, b.r_max_m);
  b.j1_Ns = b.j2_Ns = b.j0_Ns;
  b.stance = s.stance;
  const double between_s = sc.two_feet.min_double_support_s + sc.two_feet.unload_s;
  if (!s.two_feet) {
    b.gain_m = gains(c, s, s.stance, d, centre_W(c, s, s.stance).dot(d));
    b.time_s = {b.step_time_s, 2.0 * b.step_time_s + between_s};
  } else {
    control::StepPlanInputs in;
    in.icp_W = s.com_target_W + b.r_max_m * d;
    in.omega0 = omega0;
    in.rectangle_left_sole = c.contact.cop_rectangle;
    in.outer_widen_m = sc.stance_outer_widen_m;
    in.soles = s.soles;
    in.on_ground = {true, true};
    in.limits = sc.limits;
    in.unload_s = sc.two_feet.unload_s;
    in.max_shift_s = sc.two_feet.max_shift_s;
    in.cop_margin_m = sc.cop_margin_m;
    const double farthest = std::max(centre_W(c, s, model::Foot::kLeft).dot(d),
                                     centre_W(c, s, model::Foot::kRight).dot(d));
    bool found = false;
    double best_j2 = 0.0;
    for (const model::Foot stance : {model::Foot::kLeft, model::Foot::kRight}) {
      double shift_s = 0.0;
      Eigen::Vector2d cop_W;
      if (!control::weight_shift(in, stance, shift_s, cop_W)) continue;
      const std::array<double, 2> D = gains(c, s, stance, d, farthest);
      const double t1 = b.step_time_s + shift_s + sc.two_feet.unload_s;
      const double t2 = t1 + between_s + b.step_time_s;
      const double j2 = mass_kg * omega0 *
                        (b.r_max_m + D[0] * std::exp(-omega0 * t1) + D[1] * std::exp(-omega0 * t2));
      if (found && !(D[0] > b.gain_m[0] || (D[0] == b.gain_m[0] && j2 > best_j2))) continue;
      found = true;
      best_j2 = j2;
      b.stance = stance;
      b.shift_s = shift_s;
      b.gain_m = D;
      b.time_s = {t1, t2};
    }
    if (!found) b.gain_m = {0.0, 0.0};
  }
  b.steps = b.gain_m[0] > 0.0;
  if (!b.steps) return b;
  b.j1_Ns = control::j1_one_step_bound(mass_kg, omega0, b.r_max_m, b.gain_m[0], b.time_s[0]);
  b.j2_Ns = b.j1_Ns + mass_kg * omega0 * b.gain_m[1] * std::exp(-omega0 * b.time_s[1]);
  return b;
}

BoundsSupport bounds_support(const Truth& truth, bool two_feet, model::Foot stance,
                             const Eigen::Vector2d& com_target_W) noexcept {
  BoundsSupport s;
  s.two_feet = two_feet;
  s.stance = stance;
  for (const model::Foot f : {model::Foot::kLeft, model::Foot::kRight}) {
    s.soles[static_cast<std::size_t>(f)] =
        control::planar_pose_of(model::frame_pose(truth.data, model::sole_frame(f)));
  }
  s.R_WStance = model::frame_pose(truth.data, model::sole_frame(stance)).R;
  s.com_target_W = com_target_W;
  return s;
}

}  // namespace icub::hil
