// Foot placement, step 3 of the control tick (paper III-B, docs/design.md, one tick): the swing
// foot goes where the capture point will be at touchdown, predicted with the LIP (eq. 7) or the
// FLIP (eq. 8, refined every tick with the measured CoP), clamped to what the leg can reach: at
// most the largest step from the stance foot, at least the minimum step / distance between the
// feet, and no crossing of the stance foot's sagittal line (unless asked). The swing foot stays
// parallel to the stance foot (same yaw).
//
// Frames and units: world W, z up; ground-plane points are world (x, y) in m, Eigen::Vector2d;
// the stance foot's frame is its sole frame (x forward, y left) at its PlanarPose
// (control/capture_point.hpp). Pure, noexcept, no heap.
#pragma once

#include "control/capture_point.hpp"
#include "control/config_fields.hpp"
#include "model/foot_geometry.hpp"

namespace icub::control {

// The reachable set of the swing foot, relative to the stance foot. Distances are between the
// same reference point of each foot (clamp_step_target) or between the rectangle centres
// (predicted_step_target); with parallel feet and the same rectangle in both sole frames the two
// are equal.
struct StepLimits {
  double max_step_length_m = 0.3;  // largest distance from the stance foot, m (l_max of J1)
  // Smallest distance from the stance foot, m: the larger of the two is enforced (the
  // minimum step length, and the centre-to-centre clearance that keeps the feet apart).
  double min_step_length_m = 0.1;
  double min_feet_distance_m = 0.12;
  // No crossing: the swing foot stays at least this far on its own side of the stance foot's
  // sagittal line, m, in the stance sole frame: y <= -min_lateral_offset_m for a left stance
  // foot (the right foot swings), y >= +min_lateral_offset_m for a right one. May be negative
  // (a little crossing); must not exceed max_step_length_m. Ignored when allow_crossing.
  double min_lateral_offset_m = 0.1;
  bool allow_crossing = false;
  // The leg's reach along the stance foot's x axis (forward, backward), m, from the stance
  // point, both > 0; within max_step_length_m, a step of 0.25 m forward is beyond iCub's leg at
  // the one-foot CoM height (simulated: the sole stayed 2 cm above the ground; IK, control/
  // leg_ik.hpp, misses it by 38-43 mm with the pelvis in place). IK reaches 0.15 m with the pelvis
  // in place and 0.20 m with it 5 cm toward the step, where it is by touchdown (a 1.1 J0 lateral
  // push that drifts forward lands at x = 0.20 m, 1.2 mm from its target).
  double max_forward_m = 0.2;
  double max_backward_m = 0.2;
};

// Cross-field rules (Controller's constructor): max(min_step_length_m, min_feet_distance_m) <
// max_step_length_m, min_lateral_offset_m <= max_step_length_m.
template <class V>
void visit(V& v, StepLimits& c) {
  using namespace config;
  v.number("max_step_length_m", c.max_step_length_m, "m, largest distance from the stance foot",
           positive());
  v.number("min_step_length_m", c.min_step_length_m, "m, smallest distance from the stance foot",
           non_negative());
  v.number("min_feet_distance_m", c.min_feet_distance_m,
           "m, the feet's smallest centre-to-centre distance", non_negative());
  v.number("min_lateral_offset_m", c.min_lateral_offset_m,
           "m, the swing foot stays this far on its own side of the stance foot (may be < 0)",
           finite());
  v.flag("allow_crossing", c.allow_crossing, "ignore min_lateral_offset_m");
  v.number("max_forward_m", c.max_forward_m, "m, the leg's reach forward of the stance point",
           positive());
  v.number("max_backward_m", c.max_backward_m, "m, the leg's reach backward", positive());
}

// A clamped step target.
struct StepTarget {
  // Target finite, stance pose finite and limits consistent (finite, 0 <= the minimum distance <=
  // max_step_length_m, min_lateral_offset_m <= max_step_length_m). When false, p_W is the
  // admissible point beside the stance foot at the smallest lateral distance (if the stance pose
  // and limits are valid; else the stance position), a place the caller can still put the foot.
  bool valid = false;
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  // the swing foot's target, world xy, m
  double yaw_rad = 0.0;  // the swing foot's heading, rad: the stance foot's (kept parallel)
  // The same target in the stance foot's frame (x forward, y left), m.
  Eigen::Vector2d p_stance = Eigen::Vector2d::Zero();
  bool clamped = false;  // the target was moved (it lay outside the reachable set)
  // The constraints the clamped target lies on (all false when not clamped).
  bool max_length_active = false;
  bool min_distance_active = false;  // max(min_step_length_m, min_feet_distance_m)
  bool crossing_active = false;
  bool reach_active = false;  // max_forward_m or max_backward_m
};

// The point of the reachable set nearest to target_W (Euclidean, on the ground plane).
// target_W: the desired swing-foot point, world xy, m; X_WStance: the stance foot's planar pose,
// whose p_W is the same point of the stance foot (its sole origin, or its rectangle centre) and
// whose yaw defines the sagittal line; stance_foot: which foot stands (the other one swings);
// limits: the reachable set. noexcept, no heap.
StepTarget clamp_step_target(const Eigen::Vector2d& target_W, const PlanarPose& X_WStance,
                             model::Foot stance_foot, const StepLimits& limits) noexcept;

// The capture-point state a prediction starts from.
struct CapturePointInputs {
  Eigen::Vector2d icp_W = Eigen::Vector2d::Zero();  // x_cp(t), world xy, m
  Eigen::Vector2d cop_W = Eigen::Vector2d::Zero();  // measured CoP x_cop(t), world xy, m (kFlip)
  double omega0 = 0.0;                              // LIP frequency, 1/s (> 0)
  double elapsed_s = 0.0;                           // t since the step started, s
  double step_time_s = 0.55;                        // T, s
};

struct StepPlacement {
  // The predicted capture point at touchdown x_cp(T), world xy, m, before the clamp.
  Eigen::Vector2d capture_point_W = Eigen::Vector2d::Zero();
  // The swing foot's rectangle centre at touchdown: capture_point_W clamped about the stance
  // foot's rectangle centre; target.valid = false when the prediction is not finite.
  StepTarget target;
  // The swing sole origin that puts the swing foot's rectangle (the stance one mirrored in y, as
  // the feet are) centred on target.p_W with yaw target.yaw_rad, world xy, m.
  Eigen::Vector2d swing_sole_W = Eigen::Vector2d::Zero();
};

// The foot-placement target of this tick. model: kLip predicts with the CoP at the stance foot's
// centre, x_cp(T) = e^{omega0 (T - t)} (x_cp(t) - x_foot) + x_foot (eq. 7 at t = 0: the paper's
// robot computes it once, at the trigger, and keeps it; call with elapsed_s = 0 and keep the
// result to do the same); kFlip with the measured CoP, eq. 8, every tick. t is clamped to
// [0, T] in both. in: the capture-point state; rectangle_sole: the stance foot's rectangle in its
// sole frame (the control rectangle), m; X_WStanceSole: the stance sole's planar pose;
// stance_foot, limits: as clamp_step_target's. noexcept, no heap.
StepPlacement predicted_step_target(PlacementModel model, const CapturePointInputs& in,
                                    const model::FootRectangle& rectangle_sole,
                                    const PlanarPose& X_WStanceSole, model::Foot stance_foot,
                                    const StepLimits& limits) noexcept;

}  // namespace icub::control
