// Minimum-jerk interpolation: s(u) = 10 u^3 - 15 u^4 + 6 u^5, u = t / T clamped to [0, 1]. Zero
// velocity and acceleration at both ends, so references built from it start and stop smoothly.
#pragma once

#include <algorithm>

namespace icub::control {

// Position, velocity and acceleration of the normalised profile at time t of duration T (s).
struct MinJerkProfile {
  double s = 0.0;    // 0 .. 1
  double ds = 0.0;   // 1/s
  double dds = 0.0;  // 1/s^2
};

inline MinJerkProfile min_jerk(double t, double duration) noexcept {
  if (!(duration > 0.0) || t >= duration) return {1.0, 0.0, 0.0};
  if (!(t > 0.0)) return {0.0, 0.0, 0.0};
  const double u = t / duration;
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {u3 * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - 2.0 * u + u2) / duration,
          60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (duration * duration)};
}

// A point-to-point minimum-jerk trajectory of a vector (Eigen fixed-size) quantity.
template <class Vec>
struct MinJerkSegment {
  Vec from = Vec::Zero();
  Vec to = Vec::Zero();
  double duration_s = 1.0;

  void sample(double t, Vec& p, Vec& v, Vec& a) const noexcept {
    const MinJerkProfile m = min_jerk(t, duration_s);
    const Vec d = to - from;
    p = from + m.s * d;
    v = m.ds * d;
    a = m.dds * d;
  }
};

}  // namespace icub::control
