// One controller tick on a standing robot, from the installed headers and libraries: the home
// posture, the IMU upright and still, each foot carrying half the weight. Exit 0 when every
// torque is finite and within its limit; prints the version it was built against.
#include <cmath>
#include <cstdio>

#include "control/controller.hpp"
#include "icub_version.hpp"
#include "model/postures.hpp"

int main() {
  namespace control = icub::control;
  namespace model = icub::model;
  const model::Model& m = model::icub_model();
  control::Controller controller(m, control::ControllerConfig{});
  controller.activate();

  control::SensorState s;
  s.joint_position_rad = model::home_posture_rad();
  constexpr double kG = 9.81;
  s.imu.linear_acceleration_mps2 = model::Vec3(0.0, 0.0, kG);  // specific force, upright
  for (control::FtMeasurement& ft : s.foot_ft) {
    // What the foot exerts on the leg, in the sensor frame (z along the sole's -z).
    ft.force_N = model::Vec3(0.0, 0.0, -0.5 * m.total_mass_kg * kG);
  }
  const control::Command& c = controller.update(s);

  int bad = 0;
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (!std::isfinite(c.tau_Nm[j]) || std::abs(c.tau_Nm[j]) > m.torque_limit_Nm[j]) {
      std::printf("joint %s: torque %g, limit %g\n", model::kJointNames[j], c.tau_Nm[j],
                  m.torque_limit_Nm[j]);
      ++bad;
    }
  }
  std::printf("icub_push_recovery %s: %d joints, phase %d, faults 0x%x, %d torques bad\n",
              icub::kVersion, model::kNumJoints, static_cast<int>(c.phase), c.faults, bad);
  return bad == 0 && c.phase != control::Phase::kSafeStop ? 0 : 1;
}
