// Inverse kinematics of the legs for the stepping references (paper III-C, docs/design.md, one tick
// step 4, whole-body variant): the base (root_link) pose is given, from the CoM reference, and
// each leg's six joints (hip pitch, roll, yaw, knee, ankle pitch, roll) are solved for its sole
// pose. The paper's IK took about 30 ms; this one is a few microseconds (docs/design.md, targets:
// <= 20 us for both legs), so it runs every tick.
//
// Method: damped Newton (Levenberg-Marquardt) on the 6 x 6 leg Jacobian, started from the current
// joint angles so that the solution is the branch nearest the current posture. Damping
// lambda = E + bias with E = |e|_W^2 / 2 (Sugihara 2011, "Solvability-unconcerned inverse
// kinematics by the Levenberg-Marquardt method"): quadratic convergence near a solution, bounded
// steps near the straight-knee singularity and for targets out of reach. Joint limits by
// projection: each iteration clamps the joints to their limits, and a joint at a limit whose step
// points outward is frozen for that step so that the other joints take up its share (the
// constrained least-squares solution, not a clamped unconstrained one). Per-joint steps are
// scaled to at most LegIkConfig::max_step_rad. Iterations are capped. iCub's knee bends one way
// (stops -124 .. +4 deg): a solve that ends unconverged with the knee straight or bent backwards
// (the mirror branch, where Newton pushes it into its stop) is retried once with the knee bent.
//
// Only the leg's six bodies are evaluated (X_RootSole as the product of the six joint
// placements), in root coordinates: the target is X_RootSole* = X_WRoot^-1 X_WSole*, and the
// errors are frame-independent norms.
//
// Frames and units: world W (z up), root = the model's root_link frame (Frame::kRoot), sole frames
// Frame::kLeftSole / kRightSole (model/foot_geometry.hpp); m, rad. Joint vectors in the order of
// model::kJointNames. noexcept, no heap, no exceptions: the solver is built at configure time and
// every call works on fixed-size locals (the CoM helper on a preallocated model::Data).
#pragma once

#include <array>
#include <cstdint>

#include "model/data.hpp"
#include "model/foot_geometry.hpp"

namespace icub::control {

inline constexpr int kLegJoints = 6;
// One leg's joints: hip pitch, hip roll, hip yaw, knee, ankle pitch, ankle roll (rad).
using LegJointVector = Eigen::Matrix<double, kLegJoints, 1>;

enum class LegIkStatus : int {
  kConverged = 0,       // position and orientation errors within their tolerances
  kIterationLimit = 1,  // still improving when max_iterations ran out
  // The error stopped decreasing short of the tolerances: the target is out of the leg's reach
  // within its joint limits (LegIkResult::limited_joints says which joints ended at a limit), or,
  // from a start far from it, a local minimum. The joints are the best the solver found: within
  // the limits, finite.
  kUnreachable = 2,
  // A non-finite input, or a rotation that is not orthonormal: the joints are not written.
  kInvalidInput = 3,
};

struct LegIkConfig {
  double position_tolerance_m = 1e-5;       // |p_WSole* - p_WSole|, m
  double orientation_tolerance_rad = 1e-4;  // angle of R_WSole* R_WSole^T, rad
  int max_iterations = 30;                  // Newton steps per leg solve (>= 1)
  // Weight of the orientation error against the position error in the least squares, m/rad: what
  // an unreachable target trades (1 mrad of sole tilt counts as 1 mm of sole position).
  double orientation_weight_m = 1.0;
  // m^2, added to the damping E = |e|_W^2 / 2: bounds the steps near a singularity as e -> 0.
  // Small: near the hip-roll gimbal singularity a larger one slows the last iterations.
  double damping_bias = 1e-9;
  double max_step_rad = 0.3;  // largest joint change of one iteration, rad (the step is scaled)
  // Stalled: the weighted error fell by less than this fraction over each of two consecutive
  // iterations (kUnreachable when still outside the tolerances).
  double stall_ratio = 1e-3;

  // solve_base_for_com: the fixed-point iterations base += com_gain (com_desired - com).
  double com_tolerance_m = 1e-5;  // |p_WCom* - p_WCom|, m
  int com_max_iterations = 10;    // leg solves + CoM evaluations (>= 1)
  // With the soles fixed the CoM moves by about 0.8 of the base's displacement (0.79-0.84 per
  // axis at home, the legs lag), so the plain fixed point (gain 1) removes about 75% of the
  // residual per iteration (7-8 evaluations to 10 um from a few cm), gain 1.2 (~1 / 0.8) about
  // 90% (5 evaluations).
  double com_gain = 1.2;
};

struct LegIkResult {
  LegIkStatus status = LegIkStatus::kInvalidInput;
  int iterations = 0;                  // Newton steps taken (both attempts with the knee retry)
  double position_error_m = 0.0;       // final |p_WSole* - p_WSole|, m
  double orientation_error_rad = 0.0;  // final angle of R_WSole* R_WSole^T, rad
  // Bit k set: leg joint k (hip pitch, roll, yaw, knee, ankle pitch, roll) ended at a limit.
  std::uint32_t limited_joints = 0;

  bool converged() const noexcept { return status == LegIkStatus::kConverged; }
};

// Both legs, indexed by model::Foot (left 0, right 1).
struct LegsIkResult {
  std::array<LegIkResult, 2> leg{};

  bool converged() const noexcept { return leg[0].converged() && leg[1].converged(); }
  const LegIkResult& operator[](model::Foot foot) const noexcept {
    return leg[static_cast<int>(foot)];
  }
};

struct BaseForComResult {
  LegsIkResult legs;   // of the final leg solve (consistent with X_WRoot and q_ref)
  model::Se3 X_WRoot;  // the base pose found: the given orientation, the solved position (world)
  model::Vec3 p_WCom = model::Vec3::Zero();          // CoM of (X_WRoot, q_ref), world, m
  model::Vec3 com_residual_W = model::Vec3::Zero();  // p_WCom* - p_WCom, world, m
  int iterations = 0;                                // leg solves + CoM evaluations made
  bool valid = false;      // the inputs were valid (else nothing was written)
  bool converged = false;  // |com_residual_W| <= com_tolerance_m and both legs converged
};

class LegIk {
 public:
  // Finds the leg joints by name in model::kJointNames and checks that each leg is a chain from
  // the root to its sole frame (valid()). model must outlive the solver. Configure time.
  explicit LegIk(const model::Model& model, const LegIkConfig& config = {}) noexcept;

  // The model has both leg chains (the iCub model always does); when false every solve returns
  // kInvalidInput.
  bool valid() const noexcept { return valid_; }
  const LegIkConfig& config() const noexcept { return config_; }

  // Indices of a leg's joints in the 23-joint vector, in LegJointVector order.
  const std::array<int, kLegJoints>& leg_joints(model::Foot leg) const noexcept {
    return joints_[static_cast<int>(leg)];
  }
  LegJointVector leg_values(model::Foot leg, const model::JointVector& q) const noexcept;

  // X_RootSole: the sole's pose in the root_link frame for the leg's joints (the six-body chain).
  model::Se3 sole_in_root(model::Foot leg, const LegJointVector& q_leg) const noexcept;

  // One leg. X_WRoot: the base (root_link) pose, world; X_WSole: the wanted sole pose, world;
  // q_leg: in, the start (current joints, clamped into the limits first); out, the solution.
  [[nodiscard]] LegIkResult solve_leg(model::Foot leg, const model::Se3& X_WRoot,
                                      const model::Se3& X_WSole,
                                      LegJointVector& q_leg) const noexcept;

  // Both legs from q_current (23 joints, rad; the start of each leg): q_ref = q_current with
  // both legs' joints replaced by their solutions (the other 11 joints unchanged). A leg whose
  // sole pose is invalid keeps its current joints and reports kInvalidInput. An invalid X_WRoot
  // or q_current: both legs kInvalidInput, q_ref not written. q_ref may alias q_current.
  [[nodiscard]] LegsIkResult solve_legs(const model::Se3& X_WRoot, const model::Se3& X_WLeftSole,
                                        const model::Se3& X_WRightSole,
                                        const model::JointVector& q_current,
                                        model::JointVector& q_ref) const noexcept;

  // The base position for a CoM: finds p_WRoot such that the CoM of (X_WRoot, q_ref), q_ref the
  // two-leg solution for the soles, is p_WCom_desired (world, m), by fixed-point iterations
  // p_WRoot += com_gain (p_WCom_desired - p_WCom) from X_WRoot_guess.p, capped at
  // com_max_iterations; each leg solve starts from the previous one's joints (the first from
  // q_current). R_WRoot = X_WRoot_guess.R (the wanted base orientation). The upper-body joints
  // (torso, arms) come from q_current. CoM: model::forward_kinematics and model::center_of_mass
  // on the solver's own model::Data (hence not const). q_ref may alias q_current; it is not
  // written when an input is invalid.
  [[nodiscard]] BaseForComResult solve_base_for_com(const model::Vec3& p_WCom_desired,
                                                    const model::Se3& X_WRoot_guess,
                                                    const model::Se3& X_WLeftSole,
                                                    const model::Se3& X_WRightSole,
                                                    const model::JointVector& q_current,
                                                    model::JointVector& q_ref) noexcept;

 private:
  struct Chain {
    std::array<model::Se3, kLegJoints> X_PJ;  // each joint's frame in its parent's, at q = 0
    model::Se3 X_AF;                          // sole in the last body's A frame
    LegJointVector lower = LegJointVector::Zero(), upper = LegJointVector::Zero();  // rad
  };

  // Damped Newton from q (within the limits) to the target in the root body frame; q is the
  // result, weighted_error its |e|_W.
  [[nodiscard]] LegIkResult newton(const Chain& chain, const model::Se3& X_B0Target,
                                   LegJointVector& q, double& weighted_error) const noexcept;

  const model::Model* model_;
  LegIkConfig config_;
  bool valid_ = false;
  std::array<std::array<int, kLegJoints>, 2> joints_{};
  std::array<Chain, 2> chain_{};
  model::Se3 X_RootBody0_;  // the root body's A frame in the root_link frame
  model::Data data_;        // solve_base_for_com's CoM workspace
};

}  // namespace icub::control
