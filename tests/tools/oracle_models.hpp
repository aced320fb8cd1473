// The iCub model loaded into the independent oracles, KDL 1.5 and MuJoCo 2.2.2, with their
// conventions mapped to ours once, for the oracle tests and the benchmarks alike.
//
// Ours (model/model.hpp): q = [p_WB, quaternion x y z w, joints in model::kJointNames order],
// mixed v = [pdot_WB (world), omega_WB (world), qdot].
// KDL: a fixed-base tree rooted at a massless dummy link above root_link; joints indexed by q_nr.
// MuJoCo: a free joint to root_link, qpos = [p_WB, quaternion w x y z, joints in tree order],
// qvel = [pdot_WB (world), omega_WB (BODY axes), qdot in tree order]; joints matched by name.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <mujoco/mujoco.h>

#include "model/model.hpp"

namespace icub::testing {

// Path of the reduced URDF that matches the compiled-in model (the committed one, or the one
// generated from ICUB_MODEL_URDF), set by CMake as ICUB_REDUCED_URDF_PATH.
std::string reduced_urdf_path();

// Path of the full public iCub reference URDF (ICUB_REFERENCE_DIR/model.urdf); it may not exist.
std::string reference_urdf_path();

// Whole file as text; throws std::runtime_error("<path>: cannot open ...") on failure.
std::string read_text_file(const std::string& path);

// ---------------------------------------------------------------------------------------------
// KDL

// Name of the massless link added above the URDF root (KDL ignores a root link's inertia).
inline constexpr const char* kKdlDummyRoot = "oracle_dummy_root";

// URDF text for KDL: a massless dummy root link and a fixed joint from it to the URDF root link.
// `source` names the origin of the text in error messages.
std::string kdl_urdf(const std::string& urdf_text, const std::string& source);

struct KdlModel {
  KDL::Tree tree;                                   // rooted at kKdlDummyRoot
  std::array<unsigned, model::kNumJoints> joint{};  // KDL joint index (q_nr) of our joint j
  std::vector<std::pair<unsigned, double>> locked;  // (q_nr, value) of every other movable joint
};

// Loads a URDF (the reduced model or the full reference one) into KDL. Every movable URDF joint
// must be one of ours or one of the generator's locked joints (model::generated::kLockedJoints,
// held at their lock values). Throws std::runtime_error naming the file when it cannot be read
// or parsed, or when a joint is missing or unknown.
KdlModel load_kdl_model(const std::string& urdf_path);

// KDL joint positions: our joints from q_joints (kNumJoints, rad), locked joints at their values.
KDL::JntArray kdl_joint_positions(const KdlModel& kdl, const model::JointVector& q_joints);

// Pose of the URDF root link in world from our configuration q (independent of our kinematics).
KDL::Frame base_pose(const model::ConfigVector& q);

// Mass (kg), CoM (m) and rotational inertia about the CoM (kg m^2) of the whole tree, in the
// frame of the dummy root (= root_link), summed over KDL segments' RigidBodyInertia.
struct KdlMassProperties {
  double mass_kg = 0.0;
  Eigen::Vector3d p_Com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_Com = Eigen::Matrix3d::Zero();
};
KdlMassProperties kdl_mass_properties(const KdlModel& kdl, const KDL::JntArray& q);

// KDL -> Eigen.
Eigen::Matrix3d to_eigen(const KDL::Rotation& R);
Eigen::Vector3d to_eigen(const KDL::Vector& p);

// ---------------------------------------------------------------------------------------------
// MuJoCo

// URDF text for MuJoCo: a dummy "world" link and a floating joint from it to the URDF root link
// (imported as a free joint); <dynamics> and <limit> removed (no damping, friction loss or
// limit constraints) and geometry dropped; inertias rewritten in principal axes (the same
// inertia: MuJoCo 2.2.2's own diagonalisation is only accurate to about 1e-7 relative); a
// <mujoco><compiler> element that keeps static (frame) bodies unfused and the inertias as given
// (no balancing, no bounds, none from geometry).
std::string mujoco_urdf(const std::string& urdf_text, const std::string& source);

inline constexpr const char* kMujocoFreeJoint = "oracle_root_free";

struct MujocoModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MujocoDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MujocoModel = std::unique_ptr<mjModel, MujocoModelDeleter>;
using MujocoData = std::unique_ptr<mjData, MujocoDataDeleter>;

// Loads a URDF into MuJoCo through mujoco_urdf() and an in-memory VFS (no file written, no
// MJCF round trip). Throws std::runtime_error naming the file with MuJoCo's message.
MujocoModel load_mujoco_model(const std::string& urdf_path = reduced_urdf_path());

// Loads URDF (or MJCF) text into MuJoCo through an in-memory file, without the edits above;
// errors name `source`.
MujocoModel load_mujoco_text(const std::string& text, const std::string& source);

// Where our coordinates live in MuJoCo's vectors.
struct MujocoLayout {
  int free_qpos = 0;                          // qpos address of the free joint (7 entries)
  int free_dof = 0;                           // dof address of the free joint (6 entries)
  std::array<int, model::kNumJoints> qpos{};  // qpos address of our joint j
  std::array<int, model::kNumJoints> dof{};   // dof address of our joint j
};
// Throws std::runtime_error unless nq = kNq, nv = kNv and the free joint and each of our joints
// (as a hinge) are found by name.
MujocoLayout mujoco_layout(const mjModel* m);

// T (kNv x kNv, orthogonal) with v_mj = T v_mixed: identity on the linear part, R_WB^T on the
// angular part, and the permutation of joints to MuJoCo's dof order. Hence
// M = T^T M_mj T, b = T^T b_mj (Tdot v = 0, see mujoco_oracle_test.cpp), tau_mj = T tau and
// vdot = T^T qacc.
using VelocityMap = Eigen::Matrix<double, model::kNv, model::kNv>;
VelocityMap velocity_map(const MujocoLayout& layout, const model::ConfigVector& q);

// Writes d->qpos (w-first quaternion) and d->qvel = T v.
void to_mujoco_state(const MujocoLayout& layout, const model::ConfigVector& q,
                     const model::VelocityVector& v, mjData* d);

// The dense mass matrix of d->qM (after mj_forward or mj_fwdPosition).
VelocityMap mujoco_mass_matrix(const mjModel* m, const mjData* d);

}  // namespace icub::testing
