// The simulated sensors of iCub: joint encoders, joint velocities and torques, the two foot F/T
// sensors and the IMU on imu_frame, with the noise, bias and quantisation of SensorConfig. What
// the boards would report, in SI units; the noise-free values are kept as ground truth.
//
// Time alignment. sample() is called after Simulator::step(). The joint channels read
// Simulator::state() (q, v after the last physics sub-step's integration, and the actuators'
// torque); the F/T and IMU channels read Simulator::data() and state().contacts, i.e. the
// kinematics, accelerations and contact forces that the last physics sub-step used (computed
// before its integration, one sub-step, period / substeps, earlier). Between a reset() and the
// first step() the simulator holds no accelerations or contact forces for that state: sample
// only after at least one step().
//
// Foot F/T sensors (l_foot_ft_sensor, r_foot_ft_sensor). The sensor joint splits the foot body
// into the upper part (l_ankle_2) and the load L below the sensor (the l_foot link, about
// 0.383 kg, with the sole and the contact corners). As we understand the convention (iDynTree
// reads the URDF's <measure_direction>; the reference URDF says child_to_parent for every iCub
// F/T sensor), the sensor reports the wrench that the load exerts on the upper part, in the
// sensor frame S (l_foot, the sole turned 180 deg about x: x forward, y right, z down), moment
// about the origin of S. SensorConfig::ft_measure_direction selects the opposite sign instead.
// Newton-Euler for the load, in the foot body's A frame:
//   I_L a + v x* I_L v = w_upper_on_L + w_contacts + w_gravity,   w_gravity = I_L (R_WA^T g, 0),
// and data().a holds ABA's gravity-shifted a' = a - (R_WA^T g, 0), so
//   w_upper_on_L = I_L a' + v x* I_L v - w_contacts,   reading = -w_upper_on_L (child to parent).
// Standing still: reading (world axes) = sum of the foot's contact forces + m_L g, i.e. the
// measured force is the contact force minus the foot's weight, and the weight must be added back
// (the CoP needs the contact wrench). In free fall with no contact every reading is zero.
// A push on the foot body is taken to act on the upper part (the sensor does not see it).
// I_L comes from model::generated::kFtSensors. With a perturbed plant (sim/model_mismatch.hpp),
// I_L (mass, first moment and rotational inertia) is scaled by the foot body's mass ratio
// plant.inertia[b].m / icub_model().inertia[b].m, i.e. by ModelMismatch::mass_scale[b]: the load
// keeps its share of the body's mass and its CoM. That body's inertia_scale is not applied to the
// load, and realistic_placeholders does not touch it (the placeholder there is l_ankle_2, the upper
// part).
//
// IMU (imu_frame on the head, part of the chest body while the neck is locked). Orientation: the
// unit quaternion (x, y, z, w; w >= 0) of imu_frame in the IMU's earth frame
// (SensorConfig::imu_heading_rad). Angular velocity: in the IMU frame. Linear acceleration: the
// specific force a_P - g of the frame's origin P (what an accelerometer measures; standing still it
// reads R_WI^T (0, 0, +9.81)), in the IMU frame. With r the origin in A coordinates, the classical
// acceleration of P in A coordinates is
//   a_P = a.v + a.w x r + w x (v + w x r),
// and with the gravity-shifted a' in place of a the same expression gives a_P - R_WA^T g.
//
// Real-time: sample() is noexcept and does not allocate. The constructor validates and throws
// std::invalid_argument (configure time).
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "model/model.hpp"
#include "sim/sensor_config.hpp"
#include "sim/simulator.hpp"

namespace icub::sim {

// One six-axis F/T sensor's reading.
struct FtReading {
  model::Vec3 force_N = model::Vec3::Zero();    // sensor frame
  model::Vec3 torque_Nm = model::Vec3::Zero();  // sensor frame, about the sensor origin
};

// The IMU's reading.
struct ImuReading {
  // imu_frame in the IMU's earth frame: unit quaternion x, y, z, w with w >= 0.
  Eigen::Vector4d orientation_xyzw{0.0, 0.0, 0.0, 1.0};
  model::Vec3 angular_velocity_radps = model::Vec3::Zero();    // IMU frame
  model::Vec3 linear_acceleration_mps2 = model::Vec3::Zero();  // specific force a - g, IMU frame
};

// What the boards report, SI units. Joint vectors in model::kJointNames order.
struct SensorReadings {
  model::JointVector joint_position_rad = model::JointVector::Zero();  // encoders
  model::JointVector joint_velocity_radps = model::JointVector::Zero();
  model::JointVector joint_torque_Nm = model::JointVector::Zero();  // the actuators' torque
  std::array<FtReading, 2> foot_ft{};  // index static_cast<int>(model::Foot): left, right
  ImuReading imu;
};

class SensorModel {
 public:
  // plant_model: the model the Simulator was built with (possibly perturbed); config: noise,
  // bias, quantisation, seed. Throws std::invalid_argument when the model lacks the foot F/T
  // sensors or a setting is invalid (negative std or quantum, non-finite values).
  SensorModel(const model::Model& plant_model, const SensorConfig& config);

  // Readings of the simulator's current state (see the time alignment above). noexcept, no heap.
  void sample(const Simulator& sim, SensorReadings& out) noexcept;

  // Ground truth of the last sample(): the same channels without noise, bias or quantisation.
  const SensorReadings& truth() const noexcept { return truth_; }
  const SensorConfig& config() const noexcept { return config_; }

  // The foot F/T sensors' geometry, for tests and logs.
  struct FtSensorGeometry {
    int body = -1;          // the foot body
    model::Se3 X_AS;        // sensor frame in the body's A frame
    model::Inertia load_A;  // the load below the sensor: about the A origin, A coordinates (scaled)
    int sole_frame = -1;    // model::index of the foot's sole frame
  };
  const FtSensorGeometry& foot_ft_geometry(model::Foot foot) const noexcept {
    return ft_[static_cast<int>(foot)];
  }

 private:
  // One noisy channel: its settings and its own random stream.
  struct Channel {
    ChannelNoise noise;
    std::mt19937_64 rng;
    std::normal_distribution<double> unit{0.0, 1.0};
    double apply(double truth) noexcept;
    double draw() noexcept;  // bias + noise, unquantised
  };

  FtReading foot_wrench(const Simulator& sim, int foot) const noexcept;
  void imu_truth(const Simulator& sim, ImuReading& out, model::Mat3& R_WI) const noexcept;

  SensorConfig config_;
  std::array<FtSensorGeometry, 2> ft_{};
  int imu_body_ = -1;
  model::Se3 X_AI_;                             // imu_frame in its body's A frame
  model::Mat3 R_EW_ = model::Mat3::Identity();  // the IMU's earth frame <- world
  SensorReadings truth_;

  Channel encoder_, joint_velocity_, joint_torque_, ft_force_, ft_torque_, imu_orientation_,
      imu_gyro_, imu_accel_;
};

}  // namespace icub::sim
