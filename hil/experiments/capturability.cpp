#include "hil/experiments/capturability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hil/sil/sim_truth.hpp"

namespace icub::hil {
namespace {

// The support's signed margin (inside > 0) of p: the points of the feet in contact.
double margin_of(const std::array<std::array<Eigen::Vector2d, 4>, 2>& feet,
                 const std::array<bool, 2>& touching, const Eigen::Vector2d& p) noexcept {
  if (touching[0] && touching[1]) {
    std::array<Eigen::Vector2d, 8> pts;
    std::copy(feet[0].begin(), feet[0].end(), pts.begin());
    std::copy(feet[1].begin(), feet[1].end(), pts.begin() + 4);
    return hull_margin(pts, p);
  }
  return hull_margin(feet[touching[0] ? 0 : 1], p);
}

const char* support_text(const std::array<bool, 2>& touching, bool held) noexcept {
  if (touching[0] && touching[1]) return held ? "both feet, held" : "both feet's CoP rectangles";
  if (touching[0]) return held ? "the left foot, held" : "the left foot's CoP rectangle";
  return held ? "the right foot, held" : "the right foot's CoP rectangle";
}

}  // namespace

const char* capture_strategy_name(CaptureStrategy s) noexcept {
  switch (s) {
    case CaptureStrategy::kHold:
      return "hold";
    case CaptureStrategy::kBalance:
      return "balance";
    case CaptureStrategy::kStep:
      return "step";
  }
  return "?";
}

SupportState support_state(const Truth& truth, const std::array<bool, 2>& touching, double mass_kg,
                           double t_s) noexcept {
  SupportState s;
  s.t_s = t_s;
  s.icp_W = truth.icp;
  s.omega0 = truth.omega0;
  s.mass_kg = mass_kg;
  s.touching = touching;
  for (int f = 0; f < 2; ++f) {
    const auto foot = static_cast<model::Foot>(f);
    const auto i = static_cast<std::size_t>(f);
    s.soles[i] = control::planar_pose_of(model::frame_pose(truth.data, model::sole_frame(foot)));
    foot_corners_xy(truth, foot, s.box[i].data());
  }
  return s;
}

CaptureBound capture_bound(const SupportState& s, CaptureStrategy strategy,
                           const control::ControllerConfig& c, double pending_impulse_Ns,
                           const Eigen::Vector2d& push_direction_W) noexcept {
  CaptureBound b;
  b.valid = true;
  b.at_s = s.t_s;
  b.strategy = strategy;
  const double k = s.mass_kg * s.omega0;  // impulse per metre of ICP
  const Eigen::Vector2d xi = s.icp_W + (k > 0.0 ? pending_impulse_Ns / k : 0.0) * push_direction_W;
  if (!s.touching[0] && !s.touching[1]) {
    b.capturable = false;
    b.support = "no foot on the ground";
    b.outside_m = b.outside_Ns = std::numeric_limits<double>::infinity();
    return b;
  }
  if (strategy == CaptureStrategy::kHold) {
    b.support = support_text(s.touching, true);
    b.outside_m = -margin_of(s.box, s.touching, xi);
  } else {
    const model::FootRectangle& r = c.contact.cop_rectangle;
    std::array<std::array<Eigen::Vector2d, 4>, 2> rects;
    for (std::size_t f = 0; f < 2; ++f) {
      for (int q = 0; q < 4; ++q) {
        rects[f][static_cast<std::size_t>(q)] =
            s.soles[f].to_world({(q & 1) ? r.x_max : r.x_min, (q & 2) ? r.y_max : r.y_min});
      }
    }
    const double margin = margin_of(rects, s.touching, xi);
    const bool one_foot = s.touching[0] != s.touching[1];
    const bool step = one_foot && (strategy == CaptureStrategy::kStep || s.stepping);
    b.support = support_text(s.touching, false);
    b.outside_m = -margin;
    if (margin < 0.0 && step) {
      // One step more: the ICP's excess beyond the stance rectangle, e0, against what a step of
      // l_max toward it takes back after the step time, l_max e^{-omega0 T}.
      const std::size_t f = s.touching[0] ? 0 : 1;
      const Eigen::Vector2d p = s.soles[f].to_sole(xi);
      const Eigen::Vector2d q(std::clamp(p.x(), r.x_min, r.x_max),
                              std::clamp(p.y(), r.y_min, r.y_max));
      const Eigen::Vector2d d = p - q;
      const double e0 = d.norm();
      const Eigen::Vector2d u = d / e0;
      const control::StepLimits& lim = c.step.limits;
      double l_max = lim.max_step_length_m;
      if (u.x() > 1e-12) l_max = std::min(l_max, lim.max_forward_m / u.x());
      if (u.x() < -1e-12) l_max = std::min(l_max, lim.max_backward_m / -u.x());
      const double T = s.stepping ? std::max(c.step.swing.step_time_s - s.step_elapsed_s, 0.0)
                                  : c.step.swing.step_time_s;
      b.outside_m = e0 - l_max * std::exp(-s.omega0 * T);
      b.support = f == 0 ? "the left foot's CoP rectangle and one step"
                         : "the right foot's CoP rectangle and one step";
    }
  }
  b.outside_Ns = k * b.outside_m;
  b.capturable = b.outside_m <= 0.0;
  return b;
}

CaptureBound push_capture_bound(double impulse_Ns, double j0_Ns, double j1_Ns,
                                CaptureStrategy strategy, double mass_kg, double omega0,
                                double at_s) noexcept {
  CaptureBound b;
  b.valid = true;
  b.at_s = at_s;
  b.strategy = strategy;
  const bool step = strategy == CaptureStrategy::kStep;
  b.support = step ? "the push against J1 (one step)" : "the push against J0 (no step)";
  b.outside_Ns = impulse_Ns - (step ? j1_Ns : j0_Ns);
  const double k = mass_kg * omega0;
  b.outside_m = k > 0.0 ? b.outside_Ns / k : std::numeric_limits<double>::infinity();
  b.capturable = b.outside_Ns <= 0.0;
  return b;
}

}  // namespace icub::hil
