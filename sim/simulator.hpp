// The fixed-step rigid-body simulator of iCub: the plant of every SIL run (docs/design.md,
// simulator).
//
// Lockstep use: set_torque_command(), step() (one controller period = SimConfig::substeps physics
// steps), then read state() / the sensors. Semi-implicit Euler on the floating-base dynamics of
// model::aba, contact at the 8 foot-box corners, joint damping, Coulomb friction and stops, and
// first-order actuators saturated at the shared torque-limit table. Deterministic: the same
// inputs give the same bits. configure (the constructor, reset) may allocate; step() does not.
#pragma once

#include <array>
#include <cstdint>

#include "model/aba.hpp"
#include "model/data.hpp"
#include "model/foot_geometry.hpp"
#include "sim/contact.hpp"
#include "sim/crane.hpp"
#include "sim/push.hpp"
#include "sim/sim_config.hpp"

namespace icub::sim {

inline constexpr int kNumContacts = 8;  // 4 corners per foot
inline constexpr int kMaxPushes = 16;

// Why a state left physics, checked after every physics sub-step: a non-finite number, a speed no
// robot of this size reaches (kMaxSpeed: any base or joint velocity component, m/s or rad/s; the
// kinetic energy's bound without a mass matrix per sub-step), or a sole corner deeper in the
// ground than any contact model holds (kMaxPenetration_m: the contact has given way).
enum class Divergence : std::uint8_t { kNone, kNonFinite, kSpeed, kPenetration };
inline constexpr double kMaxSpeed = 100.0;
inline constexpr double kMaxPenetration_m = 0.1;
const char* to_string(Divergence d) noexcept;

// Ground truth after a step: the simulator's exact state.
struct SimState {
  double time_s = 0.0;
  model::ConfigVector q = model::neutral_configuration();
  model::VelocityVector v = model::VelocityVector::Zero();          // mixed
  model::VelocityVector vdot = model::VelocityVector::Zero();       // mixed, last physics step
  model::JointVector tau_command_Nm = model::JointVector::Zero();   // saturated command
  model::JointVector tau_actuator_Nm = model::JointVector::Zero();  // torque the actuators apply
  // Damping + Coulomb + stops + the velocity limits (their brake, and minus the actuator torque
  // they withhold): the actuators and these are the joint torques of the dynamics.
  model::JointVector tau_friction_Nm = model::JointVector::Zero();
  int velocity_limited_joints = 0;  // joints past their velocity limit in the last physics step
  std::array<ContactPoint, kNumContacts> contacts{};  // left corners 0-3, right 4-7
  model::Vec3 push_force_W = model::Vec3::Zero();   // pushes' mean force over the last sub-step, N
  model::Vec3 crane_force_W = model::Vec3::Zero();  // rope + harness on the chest, last sub-step, N
};

class Simulator {
 public:
  // model: the plant's model (possibly perturbed from the controller's, see model_mismatch.hpp).
  Simulator(const model::Model& model, const SimConfig& config);

  // Initial state; clears contacts, actuator states and pushes' history, and unhooks the crane.
  void reset(const model::ConfigVector& q, const model::VelocityVector& v) noexcept;
  // Places the robot so that the lower foot's contact plane touches z = 0 (feet flat when the
  // posture puts the soles parallel to the ground) and resets with zero velocity.
  void reset_standing(const model::JointVector& q_joints) noexcept;
  // As reset_standing, then raised by clearance_m and hung on the crane (SimConfig::crane must be
  // enabled, else it is reset_standing raised): the harness point attach_height_m above the chest
  // frame's origin and straight above the CoM (so that the robot hangs level), the hook straight
  // above it at the rope's rest length plus the stretch that carries the weight.
  void reset_hanging(const model::JointVector& q_joints, double clearance_m) noexcept;

  // Joint torque setpoints, N m, joint order; saturated at model.torque_limit_Nm.
  void set_torque_command(const model::JointVector& tau_Nm) noexcept;
  // Adds a push; returns false when kMaxPushes are already scheduled.
  [[nodiscard]] bool add_push(const Push& push) noexcept;
  void clear_pushes() noexcept { num_pushes_ = 0; }

  // The crane (attached after reset_hanging; lower() it, read its tension).
  Crane& crane() noexcept { return crane_; }
  const Crane& crane() const noexcept { return crane_; }

  // Advances one controller period; once the state has diverged, nothing (the state stays the
  // first diverged one).
  void step() noexcept;
  // kNone while the state is physical; else why it is not and since when (simulated s).
  Divergence divergence() const noexcept { return divergence_; }
  double diverged_at_s() const noexcept { return diverged_at_s_; }

  const SimState& state() const noexcept { return state_; }
  const model::Model& model() const noexcept { return model_; }
  const SimConfig& config() const noexcept { return config_; }
  // Kinematics and dynamics of the last physics step (body placements, velocities,
  // accelerations in model::Data conventions).
  const model::Data& data() const noexcept { return data_; }
  // External forces of the last physics step (contacts and pushes), model::BodyForces layout.
  const model::BodyForces& external_forces() const noexcept { return f_ext_W_; }
  // Contact corner k in its sole frame.
  static model::Vec3 contact_corner(int k) noexcept {
    return model::foot_corner(static_cast<model::Foot>(k / 4), k % 4);
  }

 private:
  void physics_step(double dt) noexcept;
  void check_divergence() noexcept;

  model::Model model_;
  SimConfig config_;
  Crane crane_;
  model::Data data_;
  SimState state_;
  model::BodyForces f_ext_W_{};
  model::JointVector damping_Nmsprad_ = model::JointVector::Zero();
  std::array<Push, kMaxPushes> pushes_{};
  int num_pushes_ = 0;
  Divergence divergence_ = Divergence::kNone;
  double diverged_at_s_ = -1.0;
};

}  // namespace icub::sim
