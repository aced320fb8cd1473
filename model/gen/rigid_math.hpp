// Small double-precision rigid-body math for the model generator: 3-vectors, row-major 3x3
// matrices, rigid transforms. Written out by hand (no Eigen) so the order of every floating-point
// operation is fixed and the generated numbers are the same on every build.
#pragma once

#include <array>
#include <cmath>

namespace icub::model::gen {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// Row-major: m[3 * row + col].
struct Mat3 {
  std::array<double, 9> m{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  double operator()(int r, int c) const { return m[static_cast<std::size_t>(3 * r + c)]; }
  double& operator()(int r, int c) { return m[static_cast<std::size_t>(3 * r + c)]; }
};

// X_AB: pose of frame B in frame A, p_A = R * p_B + p.
struct Transform {
  Mat3 R;
  Vec3 p;
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

inline Mat3 zero_mat3() {
  Mat3 z;
  z.m.fill(0.0);
  return z;
}

inline Mat3 operator*(const Mat3& a, const Mat3& b) {
  Mat3 c;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      c(r, k) = a(r, 0) * b(0, k) + a(r, 1) * b(1, k) + a(r, 2) * b(2, k);
    }
  }
  return c;
}

inline Vec3 operator*(const Mat3& a, const Vec3& v) {
  return {a(0, 0) * v.x + a(0, 1) * v.y + a(0, 2) * v.z,
          a(1, 0) * v.x + a(1, 1) * v.y + a(1, 2) * v.z,
          a(2, 0) * v.x + a(2, 1) * v.y + a(2, 2) * v.z};
}

inline Mat3 operator+(const Mat3& a, const Mat3& b) {
  Mat3 c;
  for (std::size_t i = 0; i < 9; ++i) c.m[i] = a.m[i] + b.m[i];
  return c;
}

inline Mat3 transpose(const Mat3& a) {
  Mat3 t;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) t(r, k) = a(k, r);
  }
  return t;
}

// X_AC = X_AB * X_BC.
inline Transform operator*(const Transform& ab, const Transform& bc) {
  return {ab.R * bc.R, ab.R * bc.p + ab.p};
}

// Rotation matrix of a unit quaternion (x, y, z, w), as urdf::Rotation stores it. The quaternion
// is renormalised first so that a slightly-off input still gives an orthonormal matrix.
inline Mat3 quaternion_to_matrix(double x, double y, double z, double w) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  if (n > 0.0) {
    x /= n;
    y /= n;
    z /= n;
    w /= n;
  } else {
    w = 1.0;
  }
  Mat3 R;
  R(0, 0) = 1.0 - 2.0 * (y * y + z * z);
  R(0, 1) = 2.0 * (x * y - z * w);
  R(0, 2) = 2.0 * (x * z + y * w);
  R(1, 0) = 2.0 * (x * y + z * w);
  R(1, 1) = 1.0 - 2.0 * (x * x + z * z);
  R(1, 2) = 2.0 * (y * z - x * w);
  R(2, 0) = 2.0 * (x * z - y * w);
  R(2, 1) = 2.0 * (y * z + x * w);
  R(2, 2) = 1.0 - 2.0 * (x * x + y * y);
  return R;
}

// Rotation by angle about the unit axis u (Rodrigues). Exactly the identity for angle == 0.
inline Mat3 axis_angle_to_matrix(const Vec3& u, double angle) {
  if (angle == 0.0) return Mat3{};
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const double t = 1.0 - c;
  Mat3 R;
  R(0, 0) = c + t * u.x * u.x;
  R(0, 1) = t * u.x * u.y - s * u.z;
  R(0, 2) = t * u.x * u.z + s * u.y;
  R(1, 0) = t * u.x * u.y + s * u.z;
  R(1, 1) = c + t * u.y * u.y;
  R(1, 2) = t * u.y * u.z - s * u.x;
  R(2, 0) = t * u.x * u.z - s * u.y;
  R(2, 1) = t * u.y * u.z + s * u.x;
  R(2, 2) = c + t * u.z * u.z;
  return R;
}

// URDF roll-pitch-yaw of R, with R = Rz(yaw) * Ry(pitch) * Rx(roll). Yaw is taken first and roll is
// computed from Rz(yaw)^T * R, so the angles reproduce R to rounding even at gimbal lock
// (|pitch| = pi/2), where yaw is set from whatever is left of R's first column.
inline Vec3 matrix_to_rpy(const Mat3& R) {
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double cy = std::cos(yaw);
  const double sy = std::sin(yaw);
  const double pitch = std::atan2(-R(2, 0), cy * R(0, 0) + sy * R(1, 0));
  const double roll = std::atan2(sy * R(0, 2) - cy * R(1, 2), cy * R(1, 1) - sy * R(0, 1));
  return {roll, pitch, yaw};
}

// Matrix of the URDF rpy convention (for checks): Rz(yaw) * Ry(pitch) * Rx(roll).
inline Mat3 rpy_to_matrix(const Vec3& rpy) {
  return axis_angle_to_matrix({0.0, 0.0, 1.0}, rpy.z) *
         axis_angle_to_matrix({0.0, 1.0, 0.0}, rpy.y) *
         axis_angle_to_matrix({1.0, 0.0, 0.0}, rpy.x);
}

}  // namespace icub::model::gen
