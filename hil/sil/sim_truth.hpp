// The simulator's truth for judging a run (not for control): placements, CoM, ICP, the feet's
// box corners and the signed ICP margin inside a support hull. Fixed size, noexcept, no heap.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "model/centroidal.hpp"
#include "model/foot_geometry.hpp"
#include "model/kinematics.hpp"
#include "sim/simulator.hpp"

namespace icub::hil {

struct Truth {
  model::Data data;
  double omega0 = 0.0;                            // sqrt(g / z0), z0 above the plane z = 0
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();  // world xy, m
};

inline void update_truth(const sim::Simulator& sim, Truth& t) noexcept {
  const model::Model& m = sim.model();
  model::forward_kinematics(m, t.data, sim.state().q, sim.state().v);
  model::centroidal_bias(m, t.data);
  t.omega0 = std::sqrt(m.gravity_W.norm() / std::max(t.data.p_WCom.z(), 0.05));
  t.icp = t.data.p_WCom.head<2>() + t.data.v_WCom.head<2>() / t.omega0;
}

// A foot's 4 box corners on the ground (true pose), written to pts[0..3], world xy.
inline void foot_corners_xy(const Truth& t, model::Foot foot, Eigen::Vector2d* pts) noexcept {
  const model::Se3& X = model::frame_pose(t.data, model::sole_frame(foot));
  for (int c = 0; c < 4; ++c) pts[c] = X.act(model::foot_corner(foot, c)).head<2>();
}

inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

// Signed margin of p inside the convex hull of pts (positive inside: the distance to the nearest
// edge; negative outside, at most the distance in magnitude).
template <std::size_t N>
double hull_margin(std::array<Eigen::Vector2d, N> pts, const Eigen::Vector2d& p) noexcept {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  // Andrew's monotone chain, counter-clockwise.
  std::array<Eigen::Vector2d, 2 * N> h;
  std::size_t k = 0;
  for (std::size_t i = 0; i < N; ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = N - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  double margin = 1e9;
  for (std::size_t i = 0; i + 1 < k; ++i) {
    const Eigen::Vector2d e = h[i + 1] - h[i];
    margin = std::min(margin, cross2(e, p - h[i]) / e.norm());
  }
  return margin;
}

// A point's (the ICP's by default) margin inside one foot's box, or inside the hull of both.
inline double margin_one_foot(const Truth& t, model::Foot foot, const Eigen::Vector2d& p) noexcept {
  std::array<Eigen::Vector2d, 4> pts;
  foot_corners_xy(t, foot, pts.data());
  return hull_margin(pts, p);
}
inline double margin_two_feet(const Truth& t, const Eigen::Vector2d& p) noexcept {
  std::array<Eigen::Vector2d, 8> pts;
  foot_corners_xy(t, model::Foot::kLeft, pts.data());
  foot_corners_xy(t, model::Foot::kRight, pts.data() + 4);
  return hull_margin(pts, p);
}
inline double icp_margin_one_foot(const Truth& t, model::Foot foot) noexcept {
  return margin_one_foot(t, foot, t.icp);
}
inline double icp_margin_two_feet(const Truth& t) noexcept { return margin_two_feet(t, t.icp); }

inline double lowest_corner_z(const Truth& t, model::Foot foot) noexcept {
  const model::Se3& X = model::frame_pose(t.data, model::sole_frame(foot));
  double z = 1e9;
  for (int c = 0; c < 4; ++c) z = std::min(z, X.act(model::foot_corner(foot, c)).z());
  return z;
}

}  // namespace icub::hil
