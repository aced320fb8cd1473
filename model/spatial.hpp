// Spatial algebra on fixed-size Eigen types, linear part first (as Pinocchio orders it).
//
// Motion m = (v, w): linear velocity of the frame origin and angular velocity, both in the
// frame's own coordinates. Force f = (f, n): force and moment about the frame origin.
// Se3 X_AB is the pose of frame B in frame A; act() maps B coordinates to A, act_inv() A to B.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace icub::model {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline Mat3 skew(const Vec3& a) noexcept {
  Mat3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

struct Motion {
  Vec3 v = Vec3::Zero();  // linear, m/s (or m/s^2)
  Vec3 w = Vec3::Zero();  // angular, rad/s (or rad/s^2)

  Motion operator+(const Motion& o) const noexcept { return {v + o.v, w + o.w}; }
  Motion& operator+=(const Motion& o) noexcept {
    v += o.v;
    w += o.w;
    return *this;
  }
  Vec6 to_vector() const noexcept {
    Vec6 x;
    x << v, w;
    return x;
  }
};

struct Force {
  Vec3 f = Vec3::Zero();  // force, N
  Vec3 n = Vec3::Zero();  // moment about the frame origin, N m

  Force operator+(const Force& o) const noexcept { return {f + o.f, n + o.n}; }
  Force& operator+=(const Force& o) noexcept {
    f += o.f;
    n += o.n;
    return *this;
  }
  Vec6 to_vector() const noexcept {
    Vec6 x;
    x << f, n;
    return x;
  }
};

// Motion cross product m1 x m2.
inline Motion cross(const Motion& a, const Motion& b) noexcept {
  return {a.w.cross(b.v) + a.v.cross(b.w), a.w.cross(b.w)};
}

// Force cross product m x* f.
inline Force cross(const Motion& m, const Force& f) noexcept {
  return {m.w.cross(f.f), m.w.cross(f.n) + m.v.cross(f.f)};
}

struct Se3 {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  Se3 operator*(const Se3& o) const noexcept { return {R * o.R, R * o.p + p}; }
  Se3 inverse() const noexcept { return {R.transpose(), -(R.transpose() * p)}; }
  Vec3 act(const Vec3& x) const noexcept { return R * x + p; }

  Motion act(const Motion& m) const noexcept {
    const Vec3 w = R * m.w;
    return {R * m.v + p.cross(w), w};
  }
  Motion act_inv(const Motion& m) const noexcept {
    return {R.transpose() * (m.v - p.cross(m.w)), R.transpose() * m.w};
  }
  Force act(const Force& f) const noexcept {
    const Vec3 force = R * f.f;
    return {force, R * f.n + p.cross(force)};
  }
  Force act_inv(const Force& f) const noexcept {
    return {R.transpose() * f.f, R.transpose() * (f.n - p.cross(f.f))};
  }
  // 6x6 matrix of act() on motion vectors.
  Mat6 motion_matrix() const noexcept {
    Mat6 X;
    X.topLeftCorner<3, 3>() = R;
    X.topRightCorner<3, 3>() = skew(p) * R;
    X.bottomLeftCorner<3, 3>().setZero();
    X.bottomRightCorner<3, 3>() = R;
    return X;
  }
};

// Spatial inertia about the frame origin, kept as (mass, first moment h = m c, rotational
// inertia about the origin) so that sums and changes of frame stay linear.
struct Inertia {
  double m = 0.0;         // kg
  Vec3 h = Vec3::Zero();  // kg m, first moment m * c, frame coordinates
  Mat3 I = Mat3::Zero();  // kg m^2, about the frame origin

  static Inertia from_com(double mass, const Vec3& c, const Mat3& I_com) noexcept {
    return {mass, mass * c, I_com - mass * skew(c) * skew(c)};
  }
  Vec3 com() const noexcept { return m > 0.0 ? Vec3(h / m) : Vec3::Zero(); }

  Inertia operator+(const Inertia& o) const noexcept { return {m + o.m, h + o.h, I + o.I}; }
  Inertia& operator+=(const Inertia& o) noexcept {
    m += o.m;
    h += o.h;
    I += o.I;
    return *this;
  }
  // Momentum of a body moving with velocity x.
  Force operator*(const Motion& x) const noexcept {
    return {m * x.v - h.cross(x.w), I * x.w + h.cross(x.v)};
  }
  // The same inertia expressed in frame A, given X_AB (this inertia in B).
  // Rotate, then shift the origin by p: I_A = R I R^T - (S(a) S(p) + S(p) S(a)) - m S(p)^2 with
  // a = R h, written out with S(x) S(y) = y x^T - (x . y) E.
  Inertia expressed_in_parent(const Se3& X) const noexcept {
    const Vec3 a = X.R * h;
    const Vec3& p = X.p;
    const Mat3 ap = a * p.transpose();
    Mat3 I_A = X.R * I * X.R.transpose() - ap - ap.transpose() - m * p * p.transpose();
    I_A.diagonal().array() += 2.0 * a.dot(p) + m * p.squaredNorm();
    return {m, a + m * p, I_A};
  }
  Mat6 matrix() const noexcept {
    Mat6 M;
    const Mat3 Sh = skew(h);
    M.topLeftCorner<3, 3>() = m * Mat3::Identity();
    M.topRightCorner<3, 3>() = -Sh;
    M.bottomLeftCorner<3, 3>() = Sh;
    M.bottomRightCorner<3, 3>() = I;
    return M;
  }
};

}  // namespace icub::model
