// Step trigger, step 2 of the control tick (paper III-A, docs/design.md, one tick): in single
// support, "do not step" while the ICP is inside the support polygon, i.e. step when
//   |x_cp - x_foot| > |x_edge - x_foot| + margin,
// x_foot the centre of the stance foot's rectangle, x_edge the point where the ray from x_foot
// through the ICP crosses the rectangle's contour. Distances are along that ray, so the margin is
// a length beyond the edge in the ICP's direction.
//
// The rectangle: pass the control rectangle (ContactParameters::cop_rectangle, sole x
// [-0.05, 0.10], y [-0.02, 0.02]), where the QP can put the CoP: with the ICP beyond it the CoP
// can no longer pull the ICP back, so that is the support polygon that matters; the physical box
// (model::kFootBox) is larger.
//
// Margin and hysteresis, sized to the ICP noise: control/estimator.hpp reports an RMS ICP error
// of about 0.6 mm in motion (estimator_test's sway-and-push run, 20 Hz joint-velocity filter),
// which bounds the tick-to-tick noise as well. Defaults: margin 5 mm (about 8 sigma: noise alone
// never crosses it from inside the foot), hysteresis 4 mm (the request is withdrawn only when the
// excess drops below margin - hysteresis = 1 mm, still outside the contour; 6.7 sigma below the
// firing threshold: with 3 mm, 5 sigma, step_trigger_test saw one release and re-fire in 200 s of
// an ICP held on the threshold), 3 consecutive ticks above before firing (3 ms at 1 kHz, against
// a single outlier sample; use 1 on the 100 Hz profile). After a push the ICP diverges at omega0
// (about 4.2 1/s): the margin and debounce delay the step by a few ms.
//
// Frames and units: world W, z up; ground-plane points are world (x, y) in m, Eigen::Vector2d.
// The sole pose is a PlanarPose (control/capture_point.hpp; planar_pose_of(model::Se3) converts).
#pragma once

#include "control/capture_point.hpp"
#include "control/config_fields.hpp"
#include "model/foot_geometry.hpp"

namespace icub::control {

// The trigger's geometry for one ICP and one foot.
struct SupportGeometry {
  bool valid = false;  // inputs finite and the rectangle non-degenerate; else nothing below holds
  Eigen::Vector2d foot_centre_W = Eigen::Vector2d::Zero();  // x_foot, world xy, m
  // x_edge, world xy, m: on the contour, on the ray from x_foot through the ICP (with the ICP at
  // x_foot, within 1e-12 m, the ray is taken along the sole's +x axis).
  Eigen::Vector2d edge_W = Eigen::Vector2d::Zero();
  double icp_distance_m = 0.0;   // |x_cp - x_foot|, m
  double edge_distance_m = 0.0;  // |x_edge - x_foot|, m (> 0)
  double distance_ratio = 0.0;   // icp_distance_m / edge_distance_m: 1 on the contour, > 1 outside
  double excess_m = 0.0;         // icp_distance_m - edge_distance_m, m: > 0 outside the rectangle
};

// x_foot, x_edge and the distances. rectangle_sole: the foot rectangle in its sole frame (x
// forward, y left), m, x_min < x_max and y_min < y_max; X_WSole: the stance sole's planar pose;
// icp_W: the ICP, world xy, m. valid = false for non-finite inputs or a degenerate rectangle.
SupportGeometry support_geometry(const model::FootRectangle& rectangle_sole,
                                 const PlanarPose& X_WSole, const Eigen::Vector2d& icp_W) noexcept;

struct StepTriggerConfig {
  double margin_m = 0.005;      // excess beyond the edge needed to fire, m (>= 0)
  double hysteresis_m = 0.004;  // a request is withdrawn below margin_m - hysteresis_m, m (>= 0)
  int min_ticks = 3;            // consecutive ticks above margin_m before firing (>= 1)
};

template <class V>
void visit(V& v, StepTriggerConfig& c) {
  using namespace config;
  v.number("margin_m", c.margin_m, "m, the ICP's excess beyond the rectangle's edge that fires",
           non_negative());
  v.number("hysteresis_m", c.hysteresis_m,
           "m, a request is withdrawn below margin_m - hysteresis_m", non_negative());
  v.integer("min_ticks", c.min_ticks, "ticks, consecutive ticks above margin_m before firing",
            at_least(1));
}

// The debounced, hysteretic trigger. update() once per tick in single support; reset() when the
// phase changes (a new stance foot, double support).
class StepTrigger {
 public:
  // Throws std::invalid_argument naming the StepTriggerConfig field that is not finite or out of
  // range (configure time).
  explicit StepTrigger(const StepTriggerConfig& config = {});

  // One tick. Returns whether to step (a level: true from the tick the excess has exceeded
  // margin_m for min_ticks consecutive ticks, until it drops below margin_m - hysteresis_m).
  // Invalid inputs (see support_geometry) never fire: they return false, withdraw a request and
  // restart the debounce count, and valid() reports them. Arguments as support_geometry's.
  // noexcept, no heap.
  bool update(const model::FootRectangle& rectangle_sole, const PlanarPose& X_WSole,
              const Eigen::Vector2d& icp_W) noexcept;

  // The same debounce and hysteresis on an excess computed elsewhere (m, > 0 outside: the ICP
  // outside the feet's support polygon, control/support_polygon.hpp); non-finite: invalid.
  // geometry() then holds only valid and excess_m.
  bool update(double excess_m) noexcept;

  // Back to the state after construction: no request, debounce count zero.
  void reset() noexcept;

  bool stepping() const noexcept { return stepping_; }  // the last update's result
  bool fired() const noexcept { return fired_; }  // the last update raised the request (an edge)
  bool valid() const noexcept { return geometry_.valid; }  // the last update's inputs were valid
  // Consecutive ticks above margin_m up to the last update, saturating at min_ticks.
  int ticks_above() const noexcept { return ticks_above_; }
  // The last update's x_foot, x_edge, distances and ratio.
  const SupportGeometry& geometry() const noexcept { return geometry_; }
  const Eigen::Vector2d& foot_centre_W() const noexcept { return geometry_.foot_centre_W; }
  const Eigen::Vector2d& edge_W() const noexcept { return geometry_.edge_W; }
  double distance_ratio() const noexcept { return geometry_.distance_ratio; }
  const StepTriggerConfig& config() const noexcept { return config_; }

 private:
  bool debounce() noexcept;

  StepTriggerConfig config_;
  SupportGeometry geometry_;
  bool stepping_ = false;
  bool fired_ = false;
  int ticks_above_ = 0;
};

}  // namespace icub::control
