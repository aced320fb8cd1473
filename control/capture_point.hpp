// Capture-point geometry of the stepping strategy (paper section III; docs/design.md: one tick,
// steps 2-3, and targets): the instantaneous capture point (ICP) of the linear inverted pendulum
// (LIP), its prediction at the end of a step with the CoP held at the foot centre (LIP, paper eq.
// 7) or at the measured CoP (FLIP, finite-sized foot, paper eq. 8), the one-step capturability
// bounds, and the planar sole pose the step trigger and the foot placement share.
//
// Frames and units: world frame W, z up, origin on the ground. Every ground-plane point is an
// Eigen::Vector2d of world (x, y), m; omega0 in 1/s, times in s. Header-only, pure, noexcept, no
// heap. A function given an omega0 that is not > 0 or a non-finite input returns non-finite
// values (quiet NaN): StepTrigger and clamp_step_target report those as invalid, never act on them.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/foot_geometry.hpp"
#include "model/spatial.hpp"

namespace icub::control {

// Which capture-point prediction the foot placement uses (paper III-B): kLip assumes the CoP at
// the stance foot's centre (eq. 7; the paper used it on the robot, computed once at the trigger),
// kFlip uses the measured CoP and is refined every tick of the swing (eq. 8; the paper used it in
// simulation).
enum class PlacementModel : int { kLip = 0, kFlip = 1 };

// omega0 = sqrt(g / z0) of the LIP, 1/s. com_height_m: z0, the CoM height above the contact
// plane, m (> 0). g: gravity magnitude, m/s^2 (> 0; the model's |gravity_W| is 9.81). NaN when
// either is not > 0.
inline double omega0_of(double com_height_m, double g = 9.81) noexcept {
  if (!(com_height_m > 0.0) || !(g > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(g / com_height_m);
}

// ICP x_cp = P_G x_com + xd_com / omega0, world xy, m. p_com_xy: the CoM's ground projection,
// world xy, m; v_com_xy: the CoM velocity's horizontal part, world xy, m/s; omega0: 1/s (> 0).
inline Eigen::Vector2d instantaneous_capture_point(const Eigen::Vector2d& p_com_xy,
                                                   const Eigen::Vector2d& v_com_xy,
                                                   double omega0) noexcept {
  if (!(omega0 > 0.0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return p_com_xy + v_com_xy / omega0;
}

// LIP prediction (paper eq. 7): x_cp(T) = e^{omega0 T} (x_cp(0) - x_foot) + x_foot, world xy, m.
// x_cp0: ICP now, world xy, m; x_foot: the CoP the LIP assumes (the stance foot centre), world
// xy, m; omega0: 1/s; T: time ahead, s (negative is taken as 0).
inline Eigen::Vector2d lip_capture_point_at(const Eigen::Vector2d& x_cp0,
                                            const Eigen::Vector2d& x_foot, double omega0,
                                            double T) noexcept {
  if (!(omega0 > 0.0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return std::exp(omega0 * std::max(T, 0.0)) * (x_cp0 - x_foot) + x_foot;
}

// FLIP refinement (paper eq. 8): x_cp(T) = e^{omega0 (T - t)} (x_cp(t) - x_cop(t)) + x_cop(t),
// world xy, m. x_cp_t: ICP at time t into the step, world xy, m; x_cop_t: measured CoP at t
// (the stance foot's, on the ground), world xy, m; omega0: 1/s; T: step time, s (negative taken
// as 0); t: time since the step started, s, clamped to [0, T] (a late landing, t > T, predicts
// the capture point now: x_cp(t)).
inline Eigen::Vector2d flip_capture_point_at(const Eigen::Vector2d& x_cp_t,
                                             const Eigen::Vector2d& x_cop_t, double omega0,
                                             double T, double t) noexcept {
  if (!(omega0 > 0.0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  const double step_time = std::max(T, 0.0);
  // NaN t stays NaN (std::clamp would pass it through as well): the result is then non-finite.
  const double elapsed = std::clamp(t, 0.0, step_time);
  return std::exp(omega0 * (step_time - elapsed)) * (x_cp_t - x_cop_t) + x_cop_t;
}

// One-step capturability (Koolen et al. 2012, docs/design.md, targets), N s. mass_kg: total mass,
// kg; omega0: 1/s; r_max_m: CoP reach from the foot centre toward the push inside the control
// rectangle, m; l_max_m: largest step from the stance foot, m; T: step time, s.
// Balancing alone: J0 = m omega0 r_max.
inline double j0_balance_bound(double mass_kg, double omega0, double r_max_m) noexcept {
  return mass_kg * omega0 * r_max_m;
}
// One step: J1 = m omega0 d1, d1 = r_max + l_max e^{-omega0 T}.
inline double j1_one_step_bound(double mass_kg, double omega0, double r_max_m, double l_max_m,
                                double T) noexcept {
  return mass_kg * omega0 * (r_max_m + l_max_m * std::exp(-omega0 * T));
}

// A sole's pose on the ground plane: the sole origin's world xy (m) and its heading yaw_rad
// (rad, about world z, x forward). The stance foot is flat on the ground, so its sole frame's
// x, y axes are world x, y rotated by yaw; a tilted sole is projected (its yaw is the twist angle
// about z, as control/estimator.cpp defines the heading).
struct PlanarPose {
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  // sole origin, world xy, m
  double yaw_rad = 0.0;                           // heading about world z, rad

  // Sole-frame (x, y) point -> world xy, m.
  Eigen::Vector2d to_world(const Eigen::Vector2d& p_sole) const noexcept {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return p_W + Eigen::Vector2d(c * p_sole.x() - s * p_sole.y(), s * p_sole.x() + c * p_sole.y());
  }
  // World xy point -> sole frame (x, y), m.
  Eigen::Vector2d to_sole(const Eigen::Vector2d& p_world) const noexcept {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    const Eigen::Vector2d d = p_world - p_W;
    return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  }
  bool finite() const noexcept { return p_W.allFinite() && std::isfinite(yaw_rad); }
};

// The planar pose of a sole from its world pose X_WSole (rotation sole -> world, origin in world,
// m): xy of the origin and the twist angle about world z, atan2(R10 - R01, R00 + R11) (equal to
// 2 atan2(q_z, q_w) of its quaternion; undefined only for a sole upside down).
inline PlanarPose planar_pose_of(const model::Se3& X_WSole) noexcept {
  const model::Mat3& R = X_WSole.R;
  return {X_WSole.p.head<2>(), std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1))};
}

// Centre of a foot rectangle (sole frame x, y bounds, m) in world xy, m: x_foot of the paper.
inline Eigen::Vector2d foot_centre_W(const model::FootRectangle& rectangle_sole,
                                     const PlanarPose& X_WSole) noexcept {
  return X_WSole.to_world({0.5 * (rectangle_sole.x_min + rectangle_sole.x_max),
                           0.5 * (rectangle_sole.y_min + rectangle_sole.y_max)});
}

}  // namespace icub::control
