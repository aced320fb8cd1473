#include "sim/fall_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/foot_geometry.hpp"

namespace icub::sim {

FallStatus detect_fall(const model::Model& model, const model::Data& data,
                       const FallThresholds& thresholds) noexcept {
  FallStatus s;
  const model::Se3& X_WRoot = data.X_WB[0];
  s.base_height_m = X_WRoot.p.z();
  s.tilt_deg = std::acos(std::clamp(X_WRoot.R(2, 2), -1.0, 1.0)) * (180.0 / std::numbers::pi);
  if (s.base_height_m < thresholds.min_base_height_m) {
    s.fallen = true;
    s.reason = FallReason::kBaseLow;
    return s;
  }
  if (s.tilt_deg > thresholds.max_tilt_deg) {
    s.fallen = true;
    s.reason = FallReason::kBaseTilted;
    return s;
  }
  const int left_foot = model.frame_body[model::index(model::sole_frame(model::Foot::kLeft))];
  const int right_foot = model.frame_body[model::index(model::sole_frame(model::Foot::kRight))];
  for (int b = 0; b < model::kNumBodies; ++b) {
    if (b == left_foot || b == right_foot) continue;
    const model::Se3& X = data.X_WB[b];
    const double z_origin = X.p.z();
    const double z_com = X.act(model.inertia[b].com()).z();
    if (std::min(z_origin, z_com) < thresholds.touch_margin_m) {
      s.fallen = true;
      s.reason = FallReason::kLinkTouching;
      s.body = b;
      return s;
    }
  }
  return s;
}

const char* to_string(FallReason reason) noexcept {
  switch (reason) {
    case FallReason::kNone:
      return "none";
    case FallReason::kBaseLow:
      return "base low";
    case FallReason::kBaseTilted:
      return "base tilted";
    case FallReason::kLinkTouching:
      return "link touching";
  }
  return "?";
}

}  // namespace icub::sim
