// The one per-joint torque-limit table (docs/design.md, one tick): min(URDF effort, configured
// limit). The controller's saturation, the simulator's actuators, the CAN setpoint encoding and the
// over-limit checks all read Model::torque_limit_Nm, which make_model() fills from this.
#pragma once

#include <string_view>

namespace icub::model {

struct ConfiguredTorqueLimit {
  std::string_view joint;
  double limit_Nm;
};

// The reference URDF gives the legs real limits (37 N m, hip pitch 55.5 N m) and the upper body
// a placeholder of 50000 N m. These configured values bound the upper body to the order of the
// leg actuators'; they are a design choice to be checked against the robot's motor data.
inline constexpr ConfiguredTorqueLimit kConfiguredTorqueLimits[] = {
    {"torso_pitch", 37.0},      {"torso_roll", 37.0},       {"torso_yaw", 37.0},
    {"l_shoulder_pitch", 20.0}, {"l_shoulder_roll", 20.0},  {"l_shoulder_yaw", 12.0},
    {"l_elbow", 12.0},          {"r_shoulder_pitch", 20.0}, {"r_shoulder_roll", 20.0},
    {"r_shoulder_yaw", 12.0},   {"r_elbow", 12.0},
};

}  // namespace icub::model
