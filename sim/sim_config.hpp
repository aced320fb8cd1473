// Parameters of the simulator, with the defaults the SIL runs use. Scenario files override them
// (sim/scenario.hpp); every field has a unit suffix or says its unit.
#pragma once

#include <cstdint>

#include "model/model.hpp"

namespace icub::sim {

// Compliant ground contact at the foot box corners (sim/contact.hpp).
struct ContactParams {
  double normal_stiffness_Npm = 1.0e5;     // per corner: 0.4 mm static compression standing
  double normal_damping_Nspm = 1.0e3;      // per corner, only while compressed, never pulls
  double tangential_stiffness_Npm = 1.0e5; // anchor spring of the stick/slip model
  double tangential_damping_Nspm = 1.0e3;
  double friction_coefficient = 1.0;       // Coulomb, static = kinetic
};

// Joint friction and stops, and the actuators' torque tracking.
struct JointParams {
  bool damping_from_urdf = true;           // URDF <dynamics damping> (1.0 N m s/rad on iCub)
  double damping_Nmsprad = 0.0;            // used when damping_from_urdf is false
  double coulomb_Nm = 0.0;                 // Coulomb friction, smoothed over coulomb_width_radps
  double coulomb_width_radps = 0.01;
  double stop_stiffness_Nmprad = 500.0;    // position limits as one-sided spring-dampers
  double stop_damping_Nmsprad = 5.0;
  double actuator_time_constant_s = 0.002; // first-order lag from command to joint torque
};

struct SimConfig {
  double period_s = 1.0e-3;  // controller period: one step() call
  int substeps = 4;          // physics steps per period
  ContactParams contact;
  JointParams joints;
  bool gravity = true;
  bool contact_enabled = true;
};

}  // namespace icub::sim
