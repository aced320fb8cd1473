// The swing sole's reference for a step (paper III-C): lift, move, land, towards a target that
// may move every tick (the FLIP refinement, eq. 8), with position, velocity and acceleration
// continuous whatever the target does.
//
// Horizontal: each tick the reference is re-planned as the quintic from its own current state
// (p, v, a) to the target at the landing time with zero velocity and acceleration (an online
// minimum-jerk), then advanced by one period. The target is frozen for the last
// `freeze_before_landing_s`: re-planning over a vanishing horizon would need unbounded
// accelerations. Vertical: the minimum-jerk blend from the start height to the target's plus a
// bump 16 h u^2 (1 - u)^2 (u = t / T), which peaks at the swing height h at mid-step and has zero
// slope at both ends. After T (a late touchdown) the reference keeps descending, reaching
// `late_descent_mps` within 50 ms, so the foot still finds the ground.
//
// World frame, sole origins, m, s. No heap, noexcept.
#pragma once

#include <Eigen/Core>

#include "control/config_fields.hpp"

namespace icub::control {

struct SwingConfig {
  double step_time_s = 0.55;              // T: lift-off to planned touchdown
  double swing_height_m = 0.04;           // apex above the straight line start -> target
  double freeze_before_landing_s = 0.08;  // the target is held over the last part
  double late_descent_mps = 0.05;         // downward speed after T until touchdown
};

// Cross-field rule (Controller's constructor): freeze_before_landing_s < step_time_s.
template <class V>
void visit(V& v, SwingConfig& c) {
  using namespace config;
  v.number("step_time_s", c.step_time_s, "s, T: lift-off to planned touchdown", closed(0.1, 2.0));
  v.number("swing_height_m", c.swing_height_m, "m, apex above the line start -> target",
           closed_open(0.0, 0.2));
  v.number("freeze_before_landing_s", c.freeze_before_landing_s,
           "s, the target is held over the last part of the swing (< step_time_s)",
           closed(0.0, 3600.0));
  v.number("late_descent_mps", c.late_descent_mps, "m/s, downward speed after T until touchdown",
           non_negative());
}

struct SwingSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m/s^2
};

class SwingTrajectory {
 public:
  SwingTrajectory() noexcept = default;
  explicit SwingTrajectory(const SwingConfig& config) noexcept : config_(config) {}

  // Starts a step from the sole's current position p_start (at rest) towards target, landing
  // after step_time_s (> freeze_before_landing_s; non-positive: the configured step time), its
  // apex swing_height_m (negative: the configured one; 0: the straight line).
  void start(const Eigen::Vector3d& p_start, const Eigen::Vector3d& target,
             double step_time_s = 0.0, double swing_height_m = -1.0) noexcept;

  // Advances by dt (s) with the latest target (ignored during the freeze) and returns the
  // reference at the new time. Non-finite targets are ignored (the last good one is kept).
  const SwingSample& advance(double dt, const Eigen::Vector3d& target) noexcept;

  double time_s() const noexcept { return t_; }
  double step_time_s() const noexcept { return T_; }  // this step's
  // Lands earlier, at step_time_s (> time_s() + freeze_before_landing_s, < the present one; else
  // ignored): the height from then on the quintic from its own state to the target's at rest.
  void shorten(double step_time_s) noexcept;
  const SwingSample& sample() const noexcept { return s_; }
  const Eigen::Vector3d& target() const noexcept { return target_; }
  bool target_frozen() const noexcept { return t_ >= T_ - config_.freeze_before_landing_s; }
  const SwingConfig& config() const noexcept { return config_; }

 private:
  SwingConfig config_;
  double T_ = config_.step_time_s;
  double h_ = config_.swing_height_m;  // this step's apex
  double t_ = 0.0;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d xy_p_ = Eigen::Vector2d::Zero(), xy_v_ = Eigen::Vector2d::Zero(),
                  xy_a_ = Eigen::Vector2d::Zero();
  bool shortened_ = false;  // the height from (z, vz, az) at t_short_
  double t_short_ = 0.0;
  Eigen::Vector3d z_short_ = Eigen::Vector3d::Zero();
  SwingSample s_;
};

// The quintic from (p0, v0, a0) to (pf, 0, 0) over tau, evaluated at time t in [0, tau]: position,
// velocity and acceleration. For tau <= 0 the result is pf at rest.
void quintic_to_rest(const Eigen::Vector2d& p0, const Eigen::Vector2d& v0,
                     const Eigen::Vector2d& a0, const Eigen::Vector2d& pf, double tau, double t,
                     Eigen::Vector2d& p, Eigen::Vector2d& v, Eigen::Vector2d& a) noexcept;

}  // namespace icub::control
