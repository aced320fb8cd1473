// Scenario files: everything one simulator run needs (initial posture, simulator settings,
// pushes, sensor settings, model mismatch, the posture hold's gains, fall thresholds), read from
// YAML at configure time, and ScenarioRunner, which runs one with the posture hold.
//
// Format (every key optional, unknown keys are errors; units are in the key names; every number
// has a stated range, docs/design.md "Inputs"):
//
//   description: "free text"
//   duration_s: 10.0                 # (0, 3600]
//   sim:                             # SimConfig; defaults are its embedded defaults
//     period_s: 0.001                # controller period, [0.0001, 0.1]
//     substeps: 4                    # integer in [1, 1000]; period_s / substeps is the
//                                    # physics sub-step
//     gravity: true
//     contact_enabled: true
//     contact: {normal_stiffness_Npm: 1.0e5, normal_damping_Nspm: 1.0e3,
//               tangential_stiffness_Npm: 1.0e5, tangential_damping_Nspm: 1.0e3,
//               friction_coefficient: 1.0}
//     joints: {damping_from_urdf: true, damping_Nmsprad: 0.0, coulomb_Nm: 0.0,
//              coulomb_width_radps: 0.01, stop_stiffness_Nmprad: 500.0,
//              stop_damping_Nmsprad: 5.0, actuator_time_constant_s: 0.002,
//              velocity_limits: true, velocity_limit_damping_Nmsprad: 50.0}
//                                   # velocity_limits: the URDF's, enforced (sim/sim_config.hpp)
//   initial:
//     joints_deg: {l_knee: -20.0}    # joint name -> deg; unlisted joints take the home posture
//     standing: true                 # feet on the ground (see below); false: base pose below
//     settled: true                  # standing only: start at the static equilibrium
//     drop_height_m: 0.0             # >= 0, lifts the robot (standing: the lowest sole corner)
//     base_position_m: [0, 0, 0.7]   # root_link origin, world; standing: false only
//     base_rpy_deg: [0, 0, 0]        # root_link roll, pitch, yaw (R = Rz Ry Rx); standing: false
//   posture_hold:                    # sim::PostureHold, holding initial.joints_deg
//     kp_Nmprad: 100.0
//     kd_Nmsprad: 2.0
//     gravity_compensation: live     # live | frozen (the initial value, held) | off
//   pushes:                          # at most kMaxPushes
//     - link: chest                  # a body name (model::generated::kBodies) or a frame of
//                                    # interest (model::kFrameNames); default chest
//       point_m: [0, 0, 0]           # in that link's (or frame's) URDF frame
//       direction: [0, 1, 0]         # world, normalised, non-zero
//       force_N: 40.0                # either force_N (>= 0) ...
//       impulse_Ns: 4.0              # ... or impulse_Ns (>= 0, force = impulse / duration)
//       start_s: 1.0                 # >= 0; the push ends by duration_s
//       duration_s: 0.1              # (0, 10], at least one physics sub-step
//   sensors:                         # SensorConfig
//     seed: 1                        # integer in [0, 2^64 - 1]
//     ft_measure_direction: child_to_parent   # or parent_to_child
//     imu_heading_deg: 0.0
//     encoder_rad: {noise_std: 0.0, bias: 0.0, quantum: 9.5874e-5}   # each channel: these keys
//     joint_velocity_radps: {...}    # joint_torque_Nm, ft_force_N, ft_torque_Nm,
//                                    # imu_orientation_rad, imu_gyro_radps, imu_accel_mps2
//   mismatch:                        # sim::ModelMismatch (the plant; the posture hold keeps the
//     realistic_placeholders: false  #   nominal model)
//     all: {mass_scale: 1.0, inertia_scale: 1.0}   # every body, before the per-body entries
//     bodies: {chest: {mass_scale: 1.05, inertia_scale: 1.1}}
//   fall: {min_base_height_m: 0.3, max_tilt_deg: 45.0, touch_margin_m: 0.02}
//
// Standing placement. With standing: true the posture is placed as Simulator::reset_standing()
// does (left sole level, lowest corner on the plane) and, when settled (the default, and only
// without a drop), then moved as one rigid body (height, roll, pitch about the CoM) to where the
// corner springs carry its weight with no net moment: the static equilibrium of the contact model.
// Starting at zero compression instead makes the robot sink 0.4 mm and rock about 2 mrad
// backwards (the CoM is 31 mm behind the foot boxes' centres, so the heels compress more), a
// 1 mm step of the CoM that the posture hold's slow, lightly damped sway mode (period about
// 2.3 s, damping ratio about 0.05 at kp 100, kd 2) takes many seconds to settle.
//
// Errors: load_scenario() throws std::runtime_error "<file>:<line>:<col>: <field path>: found
// <what>, expected <what>", e.g. "s.yaml:7:16: pushes[1].direction: found [0, 0, 0], expected a
// non-zero direction".
#pragma once

#include <string>
#include <vector>

#include "model/data.hpp"
#include "model/postures.hpp"
#include "sim/fall_detector.hpp"
#include "sim/model_mismatch.hpp"
#include "sim/posture_hold.hpp"
#include "sim/push.hpp"
#include "sim/sensor_config.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulator.hpp"

namespace icub::sim {

// The home posture of the iCub balancing controllers in simulation (reference README), rad,
// model::kJointNames order.
using model::home_posture_rad;

enum class GravityCompensation : int {
  kLive,    // PostureHold's contact-consistent gravity compensation at the current state
  kFrozen,  // its value at the first update, held (a constant torque: conservative)
  kOff,     // pure PD
};

struct InitialState {
  model::JointVector q_joints_rad = home_posture_rad();  // joint order
  bool standing = true;
  bool settled = true;                             // standing and no drop: static equilibrium
  double drop_height_m = 0.0;                      // >= 0
  model::Vec3 base_position_m = {0.0, 0.0, 0.7};   // world; standing == false only
  model::Vec3 base_rpy_rad = model::Vec3::Zero();  // roll, pitch, yaw; standing == false only
};

struct PostureHoldSettings {
  PostureHoldGains gains;
  GravityCompensation gravity_compensation = GravityCompensation::kLive;
};

struct ScenarioPush {
  std::string link;                           // as written in the file (body or frame name)
  model::Vec3 point_m = model::Vec3::Zero();  // as written: in that body's or frame's URDF frame
  Push push;  // body resolved; p_BPoint in the body's URDF frame; direction unit
};

struct Scenario {
  std::string source;  // file it was read from (for messages)
  std::string description;
  double duration_s = 10.0;
  SimConfig sim;
  InitialState initial;
  PostureHoldSettings hold;
  std::vector<ScenarioPush> pushes;
  SensorConfig sensors;
  ModelMismatch mismatch;
  FallThresholds fall;
};

// Reads and validates a scenario file (configure time). Throws std::runtime_error naming the
// file, the field and what was expected.
Scenario load_scenario(const std::string& path);
// The same from YAML text; source names it in messages. foreign_sections: further top-level keys
// that another reader owns (hil's experiment files add an `experiment` section); they are
// accepted and not read here.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::vector<std::string>& foreign_sections = {});

// The initial configuration the scenario asks for on the given plant (see "Standing placement").
model::ConfigVector initial_configuration(const Scenario& scenario, const model::Model& plant);

// The static equilibrium of the rigid posture q_joints on the contact model's corner springs
// (see "Standing placement"): q from Simulator::reset_standing(), then height, roll and pitch
// about the CoM by Newton's method on the vertical force and the two tipping moments. Tangential
// springs carry nothing (anchors at the corners). Falls back to the touching pose when the
// iteration does not converge (it converges in 3 to 4 iterations for the home posture).
model::ConfigVector settled_standing_configuration(const model::Model& plant,
                                                   const SimConfig& config,
                                                   const model::JointVector& q_joints);

// Energy of the plant, J, and the powers that bound the integrator's energy error (W).
struct EnergyTerms {
  double kinetic_J = 0.0;         // 1/2 v^T M(q) v, plant model
  double gravity_J = 0.0;         // -m g . p_WCom (m g z_com)
  double pd_spring_J = 0.0;       // 1/2 kp |q_ref - q|^2, minus tau_g0 . (q - q_ref) when frozen
  double contact_spring_J = 0.0;  // normal and tangential corner springs (sim/contact.hpp)
  double joint_stop_J = 0.0;      // the joint stops' springs
  double total_J = 0.0;           // sum of the above
  // Power of the conservative forces that the physics sub-steps evaluate (gravity, contact and
  // stop springs) and of the posture hold's springs, which the controller samples once a period.
  double physics_spring_power_W = 0.0;
  double pd_spring_power_W = 0.0;
};

// A scenario ready to run: the plant (nominal model with the mismatch), the simulator at the
// initial state with the pushes scheduled, and the posture hold on the nominal model (as a
// controller would have it). Construction is configure time; step() does not allocate.
class ScenarioRunner {
 public:
  explicit ScenarioRunner(const Scenario& scenario,
                          const model::Model& nominal = model::icub_model());

  // One controller period: posture hold on the current state, torque command, Simulator::step(),
  // kinematics of the new state and fall check (latched: the first fall is kept).
  void step() noexcept;

  const Scenario& scenario() const noexcept { return scenario_; }
  const Simulator& simulator() const noexcept { return sim_; }
  const model::Model& plant() const noexcept { return sim_.model(); }
  const PostureHold& hold() const noexcept { return hold_; }
  // The torque command of the last step (before the simulator's saturation), N m.
  const model::JointVector& torque_command() const noexcept { return tau_command_; }
  // Plant kinematics of the current state: placements, velocities, CoM (p_WCom, v_WCom).
  const model::Data& kinematics() const noexcept { return data_; }
  const FallStatus& fall() const noexcept { return fall_; }     // first fall, or not fallen
  double fall_time_s() const noexcept { return fall_time_s_; }  // time of fall_, or -1
  // Largest corner penetration so far, m.
  double max_penetration_m() const noexcept { return max_penetration_m_; }

  // Energy of the current state (runs crba: use for logs and tests, not per tick in the SIL).
  EnergyTerms energy() noexcept;

 private:
  void update_kinematics() noexcept;

  Scenario scenario_;
  Simulator sim_;
  PostureHold hold_;
  model::Data data_;
  model::Data energy_data_;
  model::JointVector tau_command_ = model::JointVector::Zero();
  model::JointVector tau_g0_ = model::JointVector::Zero();
  FallStatus fall_;
  double fall_time_s_ = -1.0;
  double max_penetration_m_ = 0.0;
};

}  // namespace icub::sim
