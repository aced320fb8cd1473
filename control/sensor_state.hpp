// What the controller reads each tick: the boards' measurements in SI units, with validity and
// freshness per source (docs/design.md, one tick). firmware_if::read() fills it from CAN frames;
// the in-process tests fill it from the simulator's sensor models. Fixed size, no heap.
#pragma once

#include <array>
#include <cstdint>

#include "model/model.hpp"

namespace icub::control {

// Validity of one source. valid: the last value decoded cleanly and passed range checks; age_s:
// time since that value arrived (0 = this tick). A source that is not valid keeps its last value.
struct SourceStatus {
  bool valid = true;
  double age_s = 0.0;
};

// One six-axis F/T sensor, as the strain board reports it: sensor frame, moment about the sensor
// origin, the measured wrench the foot (child) exerts on the leg (parent) (the reference URDF's
// child_to_parent measure direction; see sim/sensors.hpp).
struct FtMeasurement {
  model::Vec3 force_N = model::Vec3::Zero();
  model::Vec3 torque_Nm = model::Vec3::Zero();
  SourceStatus status;
};

// The IMU on imu_frame (head): orientation in its own gravity-aligned earth frame E (heading
// arbitrary), angular velocity and specific force in the IMU frame.
struct ImuMeasurement {
  Eigen::Vector4d orientation_xyzw{0.0, 0.0, 0.0, 1.0};  // unit quaternion of R_EI
  model::Vec3 angular_velocity_radps = model::Vec3::Zero();
  model::Vec3 linear_acceleration_mps2 = model::Vec3::Zero();
  SourceStatus status;
};

// Joint vectors in model::kJointNames order.
struct SensorState {
  double time_s = 0.0;  // the tick's time, s, monotonic
  model::JointVector joint_position_rad = model::JointVector::Zero();
  model::JointVector joint_velocity_radps = model::JointVector::Zero();  // the boards' estimate
  model::JointVector joint_torque_Nm = model::JointVector::Zero();       // measured joint torque
  std::array<SourceStatus, model::kNumJoints> joint_status{};
  std::array<FtMeasurement, 2> foot_ft{};  // index static_cast<int>(model::Foot): left, right
  ImuMeasurement imu;
};

}  // namespace icub::control
