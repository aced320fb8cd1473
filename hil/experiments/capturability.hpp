// Capturability for the fault matrix (docs/FAULTS.md, "not capturable"): from the simulator's
// truth at an instant (a fault's onset, the safe stop), whether any support the controller can
// still reach holds the true ICP, and by how much it misses (m, and as an impulse m omega0 d,
// N s). The model is the one of the push bounds (control/capture_point.hpp, push_runner.hpp's
// push_bounds): the LIP, the CoP inside a rectangle, one step of at most StepLimits'
// max_step_length_m (within max_forward_m / max_backward_m along the stance foot's x) landing
// after the step time, d1 = r + l_max e^{-omega0 T}. Pure, noexcept, no heap.
//
// Strategies:
//   hold      the safe stop's position hold: no step, the CoP anywhere on the feet in contact
//             (their physical boxes, model/foot_geometry.hpp);
//   balance   the controller balancing without a new step (an IMU lost): the CoP inside the
//             control rectangles of the feet in contact; a step under way still lands;
//   step      the controller balancing and stepping: on one foot, one step more.
// A push still to come (the analysis before the push's start) is judged by its impulse against
// J1 (stepping) or J0 (no step) at the push (PushResult::j0_Ns, j1_Ns); the part of a push under
// way not yet delivered moves the ICP by J / (m omega0) along it.
#pragma once

#include <array>
#include <cstdint>

#include "control/capture_point.hpp"
#include "control/controller_config.hpp"
#include "model/foot_geometry.hpp"

namespace icub::hil {

struct Truth;

// The truth at an instant, for the analysis.
struct SupportState {
  double t_s = -1.0;  // < 0: not taken
  Eigen::Vector2d icp_W = Eigen::Vector2d::Zero();
  double omega0 = 0.0;
  double mass_kg = 0.0;
  std::array<bool, 2> touching{};                       // left, right: a corner in contact
  std::array<control::PlanarPose, 2> soles{};           // true sole poses
  std::array<std::array<Eigen::Vector2d, 4>, 2> box{};  // the feet's box corners, world xy
  bool stepping = false;      // a step under way (the controller in kStep)
  double step_elapsed_s = 0;  // since its trigger
};

enum class CaptureStrategy : std::uint8_t { kHold, kBalance, kStep };
const char* capture_strategy_name(CaptureStrategy s) noexcept;

struct CaptureBound {
  bool valid = false;  // computed
  bool capturable = true;
  double at_s = -1.0;
  CaptureStrategy strategy = CaptureStrategy::kStep;
  const char* support = "";  // static text: what was reached for
  // > 0: the ICP this far beyond the reachable support, now (the excess a step could not take
  // back, scaled to now); <= 0: inside by -outside_m.
  double outside_m = 0.0;
  double outside_Ns = 0.0;  // m omega0 outside_m (the impulse beyond the bound)
};

// The state from the simulator's truth (hil/sil/sim_truth.hpp) at t_s.
SupportState support_state(const Truth& truth, const std::array<bool, 2>& touching, double mass_kg,
                           double t_s) noexcept;

// The analysis of a state: pending_impulse_Ns of a push under way still to come along
// push_direction_W (unit, world xy).
CaptureBound capture_bound(const SupportState& s, CaptureStrategy strategy,
                           const control::ControllerConfig& c, double pending_impulse_Ns,
                           const Eigen::Vector2d& push_direction_W) noexcept;

// A push still to come against the bound of the strategy at the push: J1 when stepping, else J0.
CaptureBound push_capture_bound(double impulse_Ns, double j0_Ns, double j1_Ns,
                                CaptureStrategy strategy, double mass_kg, double omega0,
                                double at_s) noexcept;

}  // namespace icub::hil
