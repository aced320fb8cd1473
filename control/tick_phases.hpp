// The phase boundaries of one Controller::update(), for the timing budget without a clock in
// control/ (control/ is pure computation): an observer set with Controller::set_tick_observer()
// is told when each phase ends, in this order, and reads its own clock
// (hil/experiments/timing_budget.hpp); without one (nullptr, the default) a boundary costs one test
// of a pointer.
//
//   kBegin       update() entered
//   kEstimation  the estimator (and the first tick's references) done
//   kStepping    the safety checks and the state machine done: phase changes, the step's
//                trigger, capture-point target and swing reference, the legs' IK
//   kDynamics    kinematics, the soles' Jacobians, CRBA, bias forces, the desired momentum
//                rate and this phase's contacts (the QP's inputs) done
//   kQp          the contact-wrench QP (eq. 5) solved
//   kTorques     the whole-body torques (eq. 6) and the friction compensation done
//   kEnd         saturation, the solver-failure hold and the safe stop's torques done: update()
//                returns
// In the safe stop kDynamics, kQp and kTorques are not marked, and after a failed QP or torque
// solve neither is what follows it: an observer charges the time since the last boundary it saw
// to the next one.
#pragma once

#include <cstdint>

namespace icub::control {

enum class TickPhase : std::uint8_t {
  kBegin,
  kEstimation,
  kStepping,
  kDynamics,
  kQp,
  kTorques,
  kEnd,
};
inline constexpr int kNumTickPhases = 7;

class TickObserver {
 public:
  // Called from update(): must be noexcept, heap-free and bounded (the real-time rules).
  virtual void mark(TickPhase phase) noexcept = 0;

 protected:
  ~TickObserver() = default;
};

}  // namespace icub::control
