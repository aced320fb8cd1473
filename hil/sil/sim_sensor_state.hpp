// The simulator's sensor readings as the controller's SensorState: what firmware_if::read() will
// fill from CAN frames, here straight from sim::SensorModel in one process. Every source valid
// and fresh (age 0); tests inject faults by editing the result. Header only, no heap.
#pragma once

#include "control/sensor_state.hpp"
#include "sim/sensors.hpp"

namespace icub::hil {

// Copies readings into out (time_s: the tick's time, s); resets every status to valid, age 0.
inline void to_sensor_state(const sim::SensorReadings& readings, double time_s,
                            control::SensorState& out) noexcept {
  out.time_s = time_s;
  out.joint_position_rad = readings.joint_position_rad;
  out.joint_velocity_radps = readings.joint_velocity_radps;
  out.joint_torque_Nm = readings.joint_torque_Nm;
  for (control::SourceStatus& s : out.joint_status) s = control::SourceStatus{};
  for (int f = 0; f < 2; ++f) {
    out.foot_ft[f].force_N = readings.foot_ft[f].force_N;
    out.foot_ft[f].torque_Nm = readings.foot_ft[f].torque_Nm;
    out.foot_ft[f].status = control::SourceStatus{};
  }
  out.imu.orientation_xyzw = readings.imu.orientation_xyzw;
  out.imu.angular_velocity_radps = readings.imu.angular_velocity_radps;
  out.imu.linear_acceleration_mps2 = readings.imu.linear_acceleration_mps2;
  out.imu.status = control::SourceStatus{};
}

inline control::SensorState to_sensor_state(const sim::SensorReadings& readings,
                                            double time_s) noexcept {
  control::SensorState out;
  to_sensor_state(readings, time_s, out);
  return out;
}

}  // namespace icub::hil
