// Reduction of a URDF tree to the controlled joints: bodies in controlled-joint order, every
// fixed or locked link lumped into its body, frames of interest expressed in their bodies.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/gen/rigid_math.hpp"

namespace urdf {
class ModelInterface;
}

namespace icub::model::gen {

// An input error: the message names the offending element; the caller prefixes the file name.
class GenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Position limits written for continuous joints (no finite limit): finite sentinels rather than
// infinities, so that arithmetic on limits stays finite.
inline constexpr double kUnboundedLimit = 1e300;

struct JointLimits {
  double lower = 0.0;
  double upper = 0.0;
  double effort = 0.0;
  double velocity = 0.0;
  double damping = 0.0;
  double friction = 0.0;
};

struct ReducedBody {
  std::string name;        // URDF link name
  std::string joint_name;  // controlled joint to the parent; "" for the root
  int parent = -1;
  bool continuous = false;     // joint type: continuous (true) or revolute (false)
  bool has_limit_tag = false;  // the URDF joint had a <limit> element
  Transform X_PJ;              // joint frame in the parent body frame
  Vec3 axis;                   // unit axis, zero for the root
  JointLimits limits;          // unused for the root
  double mass = 0.0;
  Vec3 com;
  std::array<double, 6> inertia{};  // about the CoM, body axes: xx, xy, xz, yy, yz, zz
  std::vector<std::string> links;   // URDF links lumped into this body (itself first)
};

struct ReducedFrame {
  std::string name;  // URDF link name
  int body = 0;
  Transform X_BF;
  bool is_body = false;  // the frame link is itself a body's link
};

struct LockedJoint {
  std::string name;
  double value = 0.0;
};

// A force/torque sensor: a fixed joint inside one body, with the inertia of its child side.
struct FtSensor {
  std::string name;        // URDF fixed joint
  std::string frame_link;  // its child link: the sensor frame
  int body = 0;
  Transform X_BS;  // sensor frame in the body frame
  double mass = 0.0;
  Vec3 com;                         // sensor frame
  std::array<double, 6> inertia{};  // about the CoM, sensor axes: xx, xy, xz, yy, yz, zz
  std::vector<std::string> links;   // the child-side links of the body (frame link first)
  std::uint32_t child_bodies = 0;   // bit b: body b hangs below the sensor
};

// A link whose <inertia> diagonal is exactly the placeholder value.
struct PlaceholderLink {
  std::string link;
  int body = 0;
  double mass = 0.0;
  Vec3 com;  // body frame
  double I_diag = 0.0;
};

struct ReducedModel {
  std::string robot_name;
  std::vector<ReducedBody> bodies;
  std::vector<ReducedFrame> frames;
  std::vector<LockedJoint> locked;            // sorted by joint name
  std::vector<FtSensor> ft_sensors;           // in spec order
  std::vector<PlaceholderLink> placeholders;  // sorted by link name
  std::vector<std::string> warnings;
  double urdf_total_mass = 0.0;  // sum of every URDF <mass>, for the lumping check
};

struct ReductionSpec {
  std::vector<std::string> joints;                    // controlled joints, parents first
  std::vector<std::pair<std::string, double>> locks;  // joint name, locked value
  std::vector<std::string> frames;                    // frame link names
  std::vector<std::string> ft_sensors;                // F/T sensor fixed joints
  double placeholder_inertia = 0.0;  // ixx = iyy = izz of a placeholder inertia; 0: none
};

// Throws GenError on any inconsistency between the spec and the URDF.
ReducedModel reduce_tree(const urdf::ModelInterface& urdf, const ReductionSpec& spec);

}  // namespace icub::model::gen
