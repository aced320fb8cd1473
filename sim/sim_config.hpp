// Parameters of the simulator, with the defaults the SIL runs use. Scenario files override them
// (sim/scenario.hpp); every field has a unit suffix or says its unit.
#pragma once

#include <cstdint>

#include "model/model.hpp"

namespace icub::sim {

// Compliant ground contact at the foot box corners (sim/contact.hpp).
struct ContactParams {
  double normal_stiffness_Npm = 1.0e5;      // per corner: 0.4 mm static compression standing
  double normal_damping_Nspm = 1.0e3;       // per corner, only while compressed, never pulls
  double tangential_stiffness_Npm = 1.0e5;  // anchor spring of the stick/slip model
  double tangential_damping_Nspm = 1.0e3;
  double friction_coefficient = 1.0;  // Coulomb, static = kinetic
};

// Joint friction and stops, and the actuators' torque tracking.
struct JointParams {
  bool damping_from_urdf = true;  // URDF <dynamics damping> (1.0 N m s/rad on iCub)
  double damping_Nmsprad = 0.0;   // used when damping_from_urdf is false
  double coulomb_Nm = 0.0;        // Coulomb friction, smoothed over coulomb_width_radps
  double coulomb_width_radps = 0.01;
  double stop_stiffness_Nmprad = 500.0;  // position limits as one-sided spring-dampers
  double stop_damping_Nmsprad = 5.0;
  double actuator_time_constant_s = 0.002;  // first-order lag from command to joint torque
  // The URDF's velocity limits (<limit velocity>): past them a motor cannot drive its joint
  // faster (its back EMF), so the actuator's torque along the motion is not applied and a
  // brake acts on the excess speed (what gravity or the other joints still drive it by).
  bool velocity_limits = true;
  double velocity_limit_damping_Nmsprad = 50.0;
};

// The start-up crane (sim/crane.hpp): a rope from a hook to a harness point on the chest, tension
// only, with the harness's damping. Off by default (nothing of it runs).
struct CraneConfig {
  bool enabled = false;
  double rest_length_m = 0.6;    // hook to harness point, unloaded
  double stiffness_Npm = 1.0e4;  // along the rope: the 33 kg robot stretches it 3.2 cm
  double damping_Nspm = 600.0;   // along the rope (about 0.5 of critical for 33 kg), never pushes
  // The harness while the rope is taut: a horizontal damper on the attachment point (the swing
  // on the rope, about 0.7 of critical for 33 kg on 0.6 m) and an angular damper on the chest.
  double harness_damping_Nspm = 200.0;
  double harness_angular_damping_Nmsprad = 20.0;
  double attach_height_m = 0.15;  // the harness point above the chest frame's origin (world z)
  double slack_margin_m = 0.03;   // lowering stops once the rope is this much slack
};

struct SimConfig {
  double period_s = 1.0e-3;  // controller period: one step() call
  int substeps = 4;          // physics steps per period
  ContactParams contact;
  JointParams joints;
  CraneConfig crane;
  bool gravity = true;
  bool contact_enabled = true;
};

}  // namespace icub::sim
