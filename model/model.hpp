// The immutable iCub model: sizes, joint order, frames of interest and the rigid-body tree in the
// form the algorithms use. Built once at configure time from the generated constexpr data.
//
// Configuration q (kNq = 30): [p_WB (3, m), quaternion of R_WB as x, y, z, w (4, unit), joints (23,
// rad)] Velocity v (kNv = 29), "mixed": [pdot_WB (3, world, m/s), omega_WB (3, world, rad/s), qdot
// (23)] Joint order is model::kJointNames (the iCub balancing controllers' order).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "model/generated/icub_model_data.hpp"
#include "model/spatial.hpp"

namespace icub::model {

inline constexpr int kNumJoints = generated::kNumJoints;
inline constexpr int kNumBodies = generated::kNumBodies;
inline constexpr int kNumFrames = generated::kNumFrames;
inline constexpr int kNq = 7 + kNumJoints;
inline constexpr int kNv = 6 + kNumJoints;
static_assert(kNumBodies == kNumJoints + 1, "one body per controlled joint plus the root");
static_assert(kNumBodies <= 32, "support masks are 32-bit");

using ConfigVector = Eigen::Matrix<double, kNq, 1>;
using VelocityVector = Eigen::Matrix<double, kNv, 1>;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using MassMatrix = Eigen::Matrix<double, kNv, kNv>;
using FrameJacobian = Eigen::Matrix<double, 6, kNv>;  // rows: linear (world), angular (world)
using ComJacobian = Eigen::Matrix<double, 3, kNv>;    // world
using CentroidalMatrix =
    Eigen::Matrix<double, 6, kNv>;  // rows: linear, angular about the CoM (world)

inline constexpr auto& kJointNames = generated::kJointNames;

// Frames of interest, in the generator's order (checked below).
enum class Frame : int {
  kLeftSole,
  kRightSole,
  kLeftFootFt,
  kRightFootFt,
  kLeftLegFt,
  kRightLegFt,
  kImu,
  kRoot,
  kChest,
};
inline constexpr std::array<std::string_view, 9> kFrameNames = {
    "l_sole",   "r_sole",    "l_foot_ft", "r_foot_ft", "l_leg_ft",
    "r_leg_ft", "imu_frame", "root_link", "chest"};

namespace detail {
constexpr bool frames_match() {
  if (kNumFrames != static_cast<int>(kFrameNames.size())) return false;
  for (int k = 0; k < kNumFrames; ++k) {
    if (std::string_view(generated::kFrames[k].name) != kFrameNames[k]) return false;
  }
  return true;
}
}  // namespace detail
static_assert(detail::frames_match(),
              "the generated model's frames of interest differ from model::Frame; regenerate with "
              "the default --frames list");

constexpr int index(Frame f) { return static_cast<int>(f); }

// Body b >= 1 is moved by joint b - 1, whose velocity index is 5 + b.
constexpr int velocity_index(int body) { return 5 + body; }
constexpr int body_of_joint(int joint) { return joint + 1; }

struct Model {
  // Tree. Body frames are the URDF body frames rotated so that each joint axis is +z (frame
  // "A" for algorithm); X_BA below maps back to the URDF body frame where needed.
  std::array<int, kNumBodies> parent{};             // -1 for the root
  std::array<Se3, kNumBodies> X_PJ{};               // joint frame at q = 0 in the parent's A frame
  std::array<Inertia, kNumBodies> inertia{};        // about the A-frame origin, A coordinates
  std::array<Mat3, kNumBodies> R_BA{};              // URDF body axes <- A axes
  std::array<std::uint32_t, kNumBodies> support{};  // bit j set when body j is b or an ancestor

  // Frames of interest, attached to bodies.
  std::array<int, kNumFrames> frame_body{};
  std::array<Se3, kNumFrames> X_AF{};  // frame pose in its body's A frame

  // Joint limits and dynamics, in joint order (URDF values).
  JointVector q_lower_rad = JointVector::Zero();
  JointVector q_upper_rad = JointVector::Zero();
  JointVector effort_limit_Nm = JointVector::Zero();
  JointVector velocity_limit_radps = JointVector::Zero();
  JointVector damping_Nmsprad = JointVector::Zero();
  JointVector friction_Nm = JointVector::Zero();
  JointVector torque_limit_Nm =
      JointVector::Zero();  // min(effort, configured): model/torque_limits.hpp

  Vec3 gravity_W{0.0, 0.0, -9.81};  // m/s^2, world
  double total_mass_kg = 0.0;
};

// Builds the model from the generated data. No heap; call at configure time.
Model make_model() noexcept;

// The process-wide iCub model, built on first use (call it during configure, not in the tick).
const Model& icub_model() noexcept;

// Index of a joint by URDF name, or -1.
int joint_index(std::string_view name) noexcept;

// A neutral configuration: base at the origin, identity orientation, joints at zero.
ConfigVector neutral_configuration() noexcept;

}  // namespace icub::model
