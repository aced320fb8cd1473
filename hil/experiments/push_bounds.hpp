// The bounds a push is measured against (Koolen et al. 2012, N-step capturability with a finite
// foot; docs/design.md, targets): J0 balancing alone, J1 one step, J2 two steps,
//   J_N = m w0 (r + sum_{k<=N} D_k e^{-w0 t_k}).
// r: the CoP's reach along the push direction d from the CoM target inside the support: on one
// foot its control rectangle (ContactParameters::cop_rectangle) from the one-foot CoM target
// (SequenceConfig::com_target_*), on two feet the hull of both feet's rectangles
// (control/support_polygon.hpp) from the CoM target given (the CoM at the run's start).
// D_k: the gain of the support's farthest point along d (rectangle centres) by step k. The feet
// alternate, the first step made by the foot that does not stand; each lands at the point of
// the reachable set (control::clamp_step_target with StepLimits, about the rectangle centre of
// the foot that landed last, the first about the stance foot's) farthest along d; D_k = max(0,
// its projection on d minus the largest projection so far, which starts at the support's).
// t_k: k step times plus (k - 1) (two_feet.min_double_support_s + two_feet.unload_s) between
// steps; from two feet the first step waits for the weight shift (control::weight_shift with the
// ICP at the reach along d) and the unload (two_feet.unload_s), as control::plan_step predicts.
// The step time: swing.step_time_s, or min_step_time_s with adaptive_step_time (the shortest the
// controller may take). The stance from two feet: of the feet for which the weight shift is
// possible, the one whose step gains the most (D_1; ties: J2, then the left).
// No gain from the first step (D_1 = 0: toward the stance foot's side, or sideways from two feet,
// where the other foot cannot cross), no step: control::plan_step takes none where it cannot
// help, so J1 = J2 = J0 (the strategy's bound is balancing alone's).
// Frames and units: world W, z up; ground-plane points world xy, m; N s. Pure, noexcept, no heap.
#pragma once

#include <array>

#include "control/capture_point.hpp"
#include "control/controller_config.hpp"
#include "model/foot_geometry.hpp"

namespace icub::hil {

struct Truth;

// The support the push starts on.
struct BoundsSupport {
  bool two_feet = false;
  model::Foot stance = model::Foot::kLeft;     // on one foot: the foot it stands on
  std::array<control::PlanarPose, 2> soles{};  // left, right
  // On one foot: the stance sole's orientation, the push direction taken into its frame (a
  // slightly tilted sole's projection, normalised); bounds_support sets it from the truth.
  model::Mat3 R_WStance = model::Mat3::Identity();
  Eigen::Vector2d com_target_W = Eigen::Vector2d::Zero();  // on two feet: the CoM target
};

struct PushBounds {
  double r_max_m = 0.0;  // the CoP's reach along d
  double j0_Ns = 0.0, j1_Ns = 0.0, j2_Ns = 0.0;
  double step_time_s = 0.0;                 // T of every step
  bool steps = false;                       // a first step gains (D_1 > 0)
  model::Foot stance = model::Foot::kLeft;  // the first step's stance foot
  double shift_s = 0.0;                     // from two feet: the weight shift's time
  std::array<double, 2> gain_m{};           // D_1, D_2
  std::array<double, 2> time_s{};           // t_1, t_2
};

// The bounds toward d (world xy, normalised here) for the controller's configuration c (its
// rectangles, CoM target, limits, step times), mass_kg and omega0 (1/s).
PushBounds push_bounds(const control::ControllerConfig& c, const BoundsSupport& support,
                       double mass_kg, double omega0, std::array<double, 2> d) noexcept;

// The support from the simulator's truth: on one foot (two_feet false) the stance foot; on two
// feet com_target_W is the CoM target.
BoundsSupport bounds_support(const Truth& truth, bool two_feet, model::Foot stance,
                             const Eigen::Vector2d& com_target_W) noexcept;

}  // namespace icub::hil
