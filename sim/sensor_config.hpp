// Settings of the simulated sensors (sim/sensors.hpp). Noise is zero-mean Gaussian with the given
// standard deviation, bias is constant (the same value on every axis of a vector channel),
// quantisation rounds the biased, noisy value to the nearest multiple of the given step (0 =
// none). Random draws come from one generator per channel, each seeded from SensorConfig::seed:
// same seed, same readings, and changing one channel's noise leaves the others' draws unchanged.
#pragma once

#include <array>
#include <cstdint>

namespace icub::sim {

struct ChannelNoise {
  double noise_std = 0.0;
  double bias = 0.0;
  double quantum = 0.0;
};

// Which of the two opposite wrenches at an F/T sensor's joint the reading reports.
enum class FtMeasureDirection {
  // The wrench the child side (for a foot sensor: the foot link l_foot, below the sensor) exerts
  // on the parent side (l_ankle_2). The reference URDF declares this for every iCub F/T sensor
  // (<measure_direction>child_to_parent</measure_direction>), and iDynTree reads it as "the
  // measured wrench is applied on the parent link". Standing, a foot sensor's force z (z down)
  // is then negative.
  kChildToParent,
  // The opposite: the parent side on the child side (the foot sensor's force z positive standing).
  kParentToChild,
};

struct SensorConfig {
  std::uint64_t seed = 1;
  // Joint encoders: 1 icubdeg = 360 / 65536 deg, no noise by default (quantisation dominates).
  ChannelNoise encoder_rad{0.0, 0.0, 3.14159265358979323846 * 2.0 / 65536.0};
  ChannelNoise joint_velocity_radps{0.0, 0.0, 0.0};  // the boards' own velocity estimate
  ChannelNoise joint_torque_Nm{0.05, 0.0, 0.0};      // the boards' torque measurement
  // Foot F/T sensors, per axis, sensor frame.
  ChannelNoise ft_force_N{0.5, 0.0, 0.0};
  ChannelNoise ft_torque_Nm{0.02, 0.0, 0.0};
  FtMeasureDirection ft_measure_direction = FtMeasureDirection::kChildToParent;
  // Constant offsets of the foot F/T readings, per foot (left, right) and axis, sensor frame, on
  // top of the channels' bias (which is one value for every axis): distinct offsets that the crane
  // start-up's calibration must recover. Zero by default.
  std::array<std::array<double, 3>, 2> ft_force_offset_N{};
  std::array<std::array<double, 3>, 2> ft_torque_offset_Nm{};
  // IMU on imu_frame.
  ChannelNoise imu_orientation_rad{0.001, 0.0, 0.0};  // small-angle noise per axis (quantum unused)
  ChannelNoise imu_gyro_radps{0.002, 0.0, 0.0};
  ChannelNoise imu_accel_mps2{0.02, 0.0, 0.0};
  // The IMU reports its orientation in its own gravity-aligned earth frame E, whose heading is
  // its own (magnetic north, or wherever it started): R_EI = Rz(imu_heading_rad) R_WI. 0: E = W.
  double imu_heading_rad = 0.0;
};

}  // namespace icub::sim
