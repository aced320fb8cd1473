#include "control/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "control/min_jerk.hpp"

namespace icub::control {

void quintic_to_rest(const Eigen::Vector2d& p0, const Eigen::Vector2d& v0,
                     const Eigen::Vector2d& a0, const Eigen::Vector2d& pf, double tau, double t,
                     Eigen::Vector2d& p, Eigen::Vector2d& v, Eigen::Vector2d& a) noexcept {
  if (!(tau > 0.0)) {
    p = pf;
    v.setZero();
    a.setZero();
    return;
  }
  t = std::clamp(t, 0.0, tau);
  // p(t) = c0 + c1 t + c2 t^2 + c3 t^3 + c4 t^4 + c5 t^5 with p(tau) = pf, v(tau) = a(tau) = 0.
  const double T2 = tau * tau, T3 = T2 * tau, T4 = T3 * tau, T5 = T4 * tau;
  const Eigen::Vector2d d = pf - p0;
  const Eigen::Vector2d c0 = p0, c1 = v0, c2 = 0.5 * a0;
  const Eigen::Vector2d c3 = (20.0 * d - (12.0 * v0 * tau) - (3.0 * a0 * T2)) / (2.0 * T3);
  const Eigen::Vector2d c4 = (-30.0 * d + (16.0 * v0 * tau) + (3.0 * a0 * T2)) / (2.0 * T4);
  const Eigen::Vector2d c5 = (12.0 * d - (6.0 * v0 * tau) - (a0 * T2)) / (2.0 * T5);
  const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
  p = c0 + c1 * t + c2 * t2 + c3 * t3 + c4 * t4 + c5 * t5;
  v = c1 + 2.0 * c2 * t + 3.0 * c3 * t2 + 4.0 * c4 * t3 + 5.0 * c5 * t4;
  a = 2.0 * c2 + 6.0 * c3 * t + 12.0 * c4 * t2 + 20.0 * c5 * t3;
}

void SwingTrajectory::start(const Eigen::Vector3d& p_start, const Eigen::Vector3d& target,
                            double step_time_s, double swing_height_m) noexcept {
  T_ = step_time_s > config_.freeze_before_landing_s ? step_time_s : config_.step_time_s;
  h_ = swing_height_m < 0.0 ? config_.swing_height_m : swing_height_m;
  shortened_ = false;
  t_ = 0.0;
  start_ = p_start;
  target_ = target.allFinite() ? target : p_start;
  xy_p_ = p_start.head<2>();
  xy_v_.setZero();
  xy_a_.setZero();
  s_.p = p_start;
  s_.v.setZero();
  s_.a.setZero();
}

const SwingSample& SwingTrajectory::advance(double dt, const Eigen::Vector3d& target) noexcept {
  const double T = T_;
  if (!target_frozen() && target.allFinite()) target_ = target;
  const double t_next = t_ + dt;

  // Horizontal: re-plan from the reference's own state, land at T.
  Eigen::Vector2d p, v, a;
  quintic_to_rest(xy_p_, xy_v_, xy_a_, target_.head<2>(), T - t_, dt, p, v, a);
  xy_p_ = p;
  xy_v_ = v;
  xy_a_ = a;

  // Vertical: blend plus bump (after shorten(): the quintic to the target's height); after T a
  // slow descent.
  const double z0 = start_.z(), zf = target_.z(), h = h_;
  if (shortened_ && t_next <= T) {
    Eigen::Vector2d pz, vz, az;
    quintic_to_rest(Eigen::Vector2d(z_short_.x(), 0.0), Eigen::Vector2d(z_short_.y(), 0.0),
                    Eigen::Vector2d(z_short_.z(), 0.0), Eigen::Vector2d(zf, 0.0), T - t_short_,
                    t_next - t_short_, pz, vz, az);
    s_.p.z() = pz.x();
    s_.v.z() = vz.x();
    s_.a.z() = az.x();
  } else if (t_next <= T) {
    const MinJerkProfile m = min_jerk(t_next, T);
    const double u = t_next / T;
    const double w = 1.0 - u;
    const double bump = 16.0 * h * u * u * w * w;
    const double dbump = 16.0 * h * (2.0 * u * w * w - 2.0 * u * u * w) / T;
    const double ddbump = 16.0 * h * (2.0 * w * w - 8.0 * u * w + 2.0 * u * u) / (T * T);
    s_.p.z() = z0 + m.s * (zf - z0) + bump;
    s_.v.z() = m.ds * (zf - z0) + dbump;
    s_.a.z() = m.dds * (zf - z0) + ddbump;
  } else {
    // Late: descend at late_descent_mps, reached over kDescentRamp_s so the velocity stays
    // continuous.
    constexpr double kDescentRamp_s = 0.05;
    const double vd = config_.late_descent_mps, tau = t_next - T;
    if (tau < kDescentRamp_s) {
      s_.p.z() = zf - vd * tau * tau / (2.0 * kDescentRamp_s);
      s_.v.z() = -vd * tau / kDescentRamp_s;
      s_.a.z() = -vd / kDescentRamp_s;
    } else {
      s_.p.z() = zf - vd * (tau - 0.5 * kDescentRamp_s);
      s_.v.z() = -vd;
      s_.a.z() = 0.0;
    }
  }
  s_.p.head<2>() = xy_p_;
  s_.v.head<2>() = xy_v_;
  s_.a.head<2>() = xy_a_;
  t_ = t_next;
  return s_;
}

void SwingTrajectory::shorten(double step_time_s) noexcept {
  if (!(step_time_s < T_) || !(step_time_s > t_ + config_.freeze_before_landing_s)) return;
  shortened_ = true;
  t_short_ = t_;
  z_short_ = Eigen::Vector3d(s_.p.z(), s_.v.z(), s_.a.z());
  T_ = step_time_s;
}

}  // namespace icub::control
