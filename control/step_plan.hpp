// Whether a step is worth taking, and with which foot: the decision behind the trigger in every
// balancing phase (docs/design.md, stepping from any stance). A step is taken only where the
// support it makes would leave the capture point at touchdown nearer than balancing alone on
// the present support would: no step where none can help (a push toward the stance foot's outer
// side, a lateral push from two feet, where the other foot cannot cross).
//
// The prediction is the LIP's (control/capture_point.hpp). From two feet, before the swing foot
// can lift, a weight shift with the CoP on the swing foot's outer edge moves the ICP over the
// stance foot (t_shift, at most max_shift_s), then the swing foot unloads (unload_s); the step's
// capture point is predicted over unload_s + T + lead with the CoP held in the stance rectangle
// (at the point nearest the ICP, where the controller holds it, or at a corner: the smallest
// excess). Balancing alone: the ICP's distance outside the present support grows as
// e^{omega0 t} over the same time. Then the N-step check: up to max_steps steps, feet
// alternating, each after a double support on the support the last one made.
//
// Frames and units: world W, z up; ground-plane points world xy, m. Pure, noexcept, no heap.
#pragma once

#include <array>

#include "control/capture_point.hpp"
#include "control/foot_placement.hpp"
#include "control/support_polygon.hpp"

namespace icub::control {

struct StepPlanInputs {
  Eigen::Vector2d icp_W = Eigen::Vector2d::Zero();  // the ICP the trigger watches, world xy, m
  double omega0 = 0.0;                              // 1/s (> 0)
  model::FootRectangle rectangle_left_sole{};       // the control rectangle (model::for_foot)
  // On one foot the stance rectangle's outer side this much further out, m (the QP's on one
  // foot: ControllerConfig's one_foot_rectangle()); two feet use rectangle_left_sole.
  double outer_widen_m = 0.0;
  std::array<PlanarPose, 2> soles{};          // left, right
  std::array<bool, 2> on_ground{true, true};  // the feet carrying the robot now
  StepLimits limits;
  double step_time_s = 0.55;   // T plus the capture lead, s
  double unload_s = 0.05;      // from two feet: the swing foot's unload, s
  double max_shift_s = 0.25;   // from two feet: the weight shift's longest time, s
  double cop_margin_m = 0.01;  // the shift's CoP this far inside the swing foot's edge, m
  double min_gain_m = 0.01;    // a step must leave the capture point this much nearer, m
  // The N-step check: after a touchdown the next step waits this long, s, with the CoP at the
  // support's point nearest the capture point; at most max_steps steps (1 to kMaxPlanSteps).
  double min_double_support_s = 0.1;
  int max_steps = 3;
};

inline constexpr int kMaxPlanSteps = 3;

struct StepPlan {
  bool step = false;  // worth stepping (a feasible choice with the gain); else balance alone
  model::Foot stance = model::Foot::kLeft;  // the foot to stand on; the other swings
  double shift_s = 0.0;                     // the weight shift's predicted time, s (two feet)
  Eigen::Vector2d shift_cop_W = Eigen::Vector2d::Zero();  // the shift's CoP, world xy, m
  StepPlacement placement;  // the capture point at touchdown and the clamped target
  // The capture point's distance outside the support at touchdown, m (<= 0: captured): with
  // the step, and balancing alone on the present support.
  double excess_step_m = 0.0;
  double excess_balance_m = 0.0;
  double excess_now_m = 0.0;  // the ICP's outside the present support now, m
  // The N-step check: the first step above, then each next one with the other foot from the
  // support the one before made (a double support, a weight shift, an unload), until one
  // captures or max_steps.
  // steps_to_capture: the first step whose support holds its capture point at touchdown (1 to
  // max_steps), 0 when none does: the first step is then a best effort (its capture point the
  // nearest to its support). excess_after_m[k]: the capture point's excess after step k + 1, m
  // (NaN beyond planned_steps).
  int steps_to_capture = 0;
  int planned_steps = 0;
  std::array<double, kMaxPlanSteps> excess_after_m{};
};

// From two feet: the weight shift onto stance. The CoP on the swing foot's outer edge (the ICP's
// x clamped into the rectangle, cop_margin_m inside) drives the ICP away from it; the shift ends
// when the ICP's lateral coordinate in the stance sole frame reaches the stance rectangle's inner
// edge (t_s 0 when it is there already), or after max_shift_s (the controller's timeout: the step
// goes then). false: the ICP lies beyond the swing foot's CoP, and the shift would drive it away
// from the stance foot. t_s: s; cop_W: the shift's CoP, world xy, m.
bool weight_shift(const StepPlanInputs& in, model::Foot stance, double& t_s,
                  Eigen::Vector2d& cop_W) noexcept;

// The best step from the present support: one foot on the ground (on_ground one true) steps with
// the other; two feet try both feet as stance and keep the smaller excess at touchdown (the
// best effort where none captures), then check the steps after it. step: the first step leaves
// the capture point nearer than balancing alone by min_gain_m (greedy: each step must help on
// its own), and a step can move the support's edge out by min_gain_m toward the ICP (from the
// present support's point nearest it): the swing foot at the reachable point farthest that way.
// Toward the stance foot's outer side no step can (the swing foot cannot cross): none is
// taken there, however the prediction's corners fall. At most 2 + (max_steps - 1) steps
// evaluated.
StepPlan plan_step(const StepPlanInputs& in) noexcept;

// How far beyond the support the ICP may lie, along the ray from origin_W through direction u_W
// (unit, world xy), and be captured within `steps` steps (0: balancing alone, the support's own
// edge), m: bisection to 0.1 mm on the distance from origin_W (in [0, 2] m) with the ICP at
// origin_W + s u_W; NaN when origin_W is not captured. For reports and bounds (16 plan_step
// calls), not for every tick.
double capturable_distance_m(const StepPlanInputs& in, const Eigen::Vector2d& origin_W,
                             const Eigen::Vector2d& u_W, int steps) noexcept;

}  // namespace icub::control
