// How far a crossing step could reach: the farthest the swing sole can be put across the stance
// foot's sagittal line (flat on the ground, at the stance sole's height and heading) with the
// legs at least min_clearance_m apart, for the one-foot posture of the push experiment's set-up.
// The foot placement forbids crossing (control/foot_placement.hpp, StepLimits); this says what a
// crossing step would have to work with against an inward push.
//
// The legs as shapes: the thigh a capsule on the segment hip (the hip roll joint's origin, where
// the hip pitch and roll axes meet) to knee joint origin, the shank one from the knee to the ankle
// pitch joint origin (forward kinematics of the model), each foot its collision box
// (model::kFootBox, kFootBoxThickness_m thick, its bottom on the contact plane). Checked between
// the legs: each capsule of one against each capsule of the other, the two foot boxes, and each
// capsule against the other leg's foot box. The swing leg's joints from control::LegIk with the
// base held (a target it cannot reach within its joint limits is out of reach).
//
// The posture (one_foot_posture): the one the set-up's controller aims at on one foot, computed
// rather than taken from a simulated set-up (PushRunner::run_setup) so that it mirrors for the
// other foot (to 0.1 mm: the model's masses are not quite symmetric) and needs no simulation: the
// home posture standing, then the CoM over SequenceConfig's one-foot target (com_target_x_m,
// com_target_y_m in the stance sole frame) lowered by com_lowering_m, the pelvis at the home
// orientation, the swing sole lift_height_m above where it stood (LegIk::solve_base_for_com), the
// upper body at home. The simulated set-up's posture (its pelvis 2 mm and 0.3 deg off this one)
// gives the same reach to 0.2 mm.
//
// Frames and units: the stance sole frame S (x forward, y left, z up, the sole at the origin); the
// lateral position "across" is measured from the stance sole's origin toward its outer side
// (+y for the left stance foot, -y for the right): > 0 is a crossing step, < 0 the swing sole on
// its own side. m, rad. Analysis code (configure time): it allocates.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "control/controller_config.hpp"
#include "control/leg_ik.hpp"
#include "hil/experiments/segment_distance.hpp"
#include "model/foot_geometry.hpp"

namespace icub::hil {

// The reference model's leg collision geometry is meshes (not shipped with it), so the capsule
// radii are read off its fixed frames. Thigh: its back contact frame lies 0.051 m behind the hip-
// knee line and the boards inside it 0.040 m to either side.
inline constexpr double kThighRadius_m = 0.05;
// Shank: the shin skin's taxels lie 0.048-0.050 m to either side of the knee-ankle line below the
// knee and 0.05-0.06 m in front; a solid cylinder with the shank's axial inertia has 0.046 m.
inline constexpr double kShankRadius_m = 0.045;
// The reference model's foot collision box is 1 mm thick.
inline constexpr double kFootBoxThickness_m = 0.001;

enum class LegBody : int { kThigh, kShank, kFootBox };
struct BodyRef {
  model::Foot foot = model::Foot::kLeft;
  LegBody body = LegBody::kThigh;
};
// "left thigh", "right foot box".
std::string body_name(BodyRef b);

// The legs' shapes, indexed by model::Foot, in the frame the forward kinematics ran in.
struct LegShapes {
  std::array<Segment, 2> thigh, shank;
  std::array<OrientedBox, 2> foot;
};
// data: forward kinematics done.
LegShapes leg_shapes(const model::Data& data);

// The nearest pair of bodies of different legs and their surfaces' distance, m (< 0: capsules
// that overlap by that much; boxes that meet: 0).
struct LegsClearance {
  double distance_m = 0.0;
  BodyRef a, b;
};
LegsClearance legs_clearance(const LegShapes& shapes);

// The set-up's one-foot posture, in the stance sole frame (see above).
struct OneFootPosture {
  model::Foot stance = model::Foot::kLeft;
  model::Se3 X_SRoot;                                 // root_link, stance sole frame
  model::JointVector q = model::JointVector::Zero();  // rad
  // The CoM and the stance leg converged within the limits (the lifted swing sole, a start for
  // its IK, need not: one_foot_posture).
  bool valid = false;
};
OneFootPosture one_foot_posture(const model::Model& model, const control::SequenceConfig& seq,
                                model::Foot stance);

struct CrossingReachConfig {
  double min_clearance_m = 0.01;
  // The fore/aft offsets of the swing sole, stance sole frame: x_min_m, x_min_m + x_step_m, ...
  // up to x_max_m.
  double x_min_m = -0.1, x_max_m = 0.1, x_step_m = 0.025;
  // The lateral positions tried, "across": from scan_from_m down to scan_to_m in scan_step_m (the
  // first that fits is bisected against the one before to resolution_m).
  double scan_from_m = 0.15, scan_to_m = -0.3, scan_step_m = 0.0025;
  double resolution_m = 1e-4;
};

// One placement of the swing sole.
struct PlacementCheck {
  control::LegIkStatus ik = control::LegIkStatus::kInvalidInput;
  LegsClearance clearance;  // where the IK converged
  bool fits = false;        // the IK converged and clearance >= min_clearance_m
};

enum class ReachLimit : int {
  kNone = 0,       // nothing fits over the scan (reach NaN), or the scan's first already fits
  kClearance = 1,  // just beyond the reach the legs come closer than min_clearance_m
  kLegReach = 2,   // just beyond the reach the IK cannot reach within the joint limits
};

struct ReachAtX {
  double x_m = 0.0;
  double reach_m = 0.0;      // across, m; NaN where nothing fits
  double clearance_m = 0.0;  // at the reach
  ReachLimit limit = ReachLimit::kNone;
  LegsClearance beyond;  // kClearance: the nearest pair resolution_m beyond the reach
};

struct CrossingReach {
  model::Foot stance = model::Foot::kLeft;
  bool valid = false;  // the posture was valid
  double min_clearance_m = 0.0;
  std::vector<ReachAtX> at;
  std::size_t best = 0;     // the largest reach (ties: the smallest |x|)
  std::size_t at_zero = 0;  // the offset nearest x = 0
};

class CrossingReachAnalysis {
 public:
  CrossingReachAnalysis(const model::Model& model, const OneFootPosture& posture,
                        const CrossingReachConfig& config = {});

  // The swing sole at (x_m, across_m), flat at the stance sole's height and heading.
  PlacementCheck check(double x_m, double across_m);
  // The reach at each fore/aft offset.
  CrossingReach run();
  // The swing sole's pose for (x_m, across_m), stance sole frame.
  model::Se3 swing_target(double x_m, double across_m) const noexcept;

 private:
  ReachAtX reach_at(double x_m);

  const model::Model& model_;
  OneFootPosture posture_;
  CrossingReachConfig config_;
  control::LegIk ik_;
  model::Data data_;
};

// The push sweep's line for a stance: the reach at x = 0 and the best, what limits them, and what
// the placement allows (limits); bound_clearance_m: the legs' clearance with the swing sole at the
// placement's innermost lateral position at x = 0 (NaN: not said).
std::string crossing_reach_line(
    const CrossingReach& r, const control::StepLimits& limits,
    double bound_clearance_m = std::numeric_limits<double>::quiet_NaN());
// The line for the controller's configuration c: the posture from c.sequence, the default
// CrossingReachConfig, the placement's bound from c.step.limits.
std::string crossing_reach_summary(const model::Model& model, const control::ControllerConfig& c,
                                   model::Foot stance);

}  // namespace icub::hil
