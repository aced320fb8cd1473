// What the controller writes each tick: joint torque setpoints and its own status. Fixed size.
#pragma once

#include <cstdint>

#include "model/model.hpp"

namespace icub::control {

// Phases of the controller's state machine (control/controller.hpp).
enum class Phase : std::uint8_t {
  kStartup,  // waiting for the estimator (IMU heading, gyro bias)
  kTwoFeetBalance,
  kShiftCom,        // CoM reference moves over the stance foot (Controller::stance())
  kUnloadSwing,     // the swing foot's normal force ramps to zero
  kLiftSwing,       // the swing foot rises
  kOneFootBalance,  // on the stance foot
  kStep,            // the swing foot swings to the capture-point target
  kTouchdown,       // the swing foot loads, the CoM goes to the middle of the feet
  kSafeStop,        // position hold with the hold posture's static torques; never zero torque
};
inline constexpr int kNumPhases = 9;

const char* phase_name(Phase phase) noexcept;

// Fault bits (Command::faults). Sticky until the controller is reset.
enum FaultBit : std::uint32_t {
  kFaultNone = 0,
  kFaultInvalidJoint = 1u << 0,  // non-finite or out-of-range joint position or velocity
  kFaultInvalidImu = 1u << 1,
  kFaultInvalidFt = 1u << 2,
  kFaultStaleSensor = 1u << 3,   // a source older than its allowance
  kFaultQpInfeasible = 1u << 4,  // contact-wrench QP infeasible or capped
  kFaultTorqueSolve = 1u << 5,   // non-finite torque solution
  kFaultFall = 1u << 6,          // CoM or base outside the recoverable range
  kFaultStepTimeout = 1u << 7,   // no touchdown within StepConfig::max_late_s after the step time
};

// Degradations (Command::degraded): what the controller does without, this tick (not sticky;
// docs/FAULTS.md). Not faults: none of them leads to the safe stop.
enum DegradedBit : std::uint32_t {
  kDegradedNone = 0,
  kDegradedLeftFt = 1u << 0,   // the left foot's F/T unusable (invalid or stale this tick)
  kDegradedRightFt = 1u << 1,  // the right foot's
  // An F/T unusable (with the FLIP configured): no measured CoP, so the step's placement is the
  // LIP (eq. 7, the CoP assumed at the stance foot's centre), predicted every tick from the ICP
  // over the time left instead of the FLIP refinement (eq. 8); the estimator's contact states and
  // CoPs hold their last good values, and with the right F/T unusable the touchdown is taken from
  // kinematics (StepConfig::kinematic_touchdown_height_m).
  kDegradedPlacementLip = 1u << 2,
  // The IMU unusable: the base orientation and angular velocity from the feet in contact (the
  // fixed-foot assumption, EstimatedState::base_from_feet).
  kDegradedImu = 1u << 3,
  // An arm joint lost (bad past SafetyConfig::max_invalid_input_ticks): the estimate holds it at
  // its last good value, its torque holds it there, and the robot keeps balancing.
  kDegradedArmHeld = 1u << 4,
  // A source was lost since activate() (an arm joint or the IMU): no new step and no one-foot
  // request; a step under way finishes, a lifted foot is put down (a step to the capture point's
  // placement), and the robot stands on two feet.
  kDegradedTwoFeetOnly = 1u << 5,
};

struct Command {
  model::JointVector tau_Nm =
      model::JointVector::Zero();  // setpoints, within model::torque_limit_Nm
  Phase phase = Phase::kStartup;
  std::uint32_t faults = kFaultNone;       // FaultBit mask
  std::uint32_t degraded = kDegradedNone;  // DegradedBit mask, this tick's
};

}  // namespace icub::control
