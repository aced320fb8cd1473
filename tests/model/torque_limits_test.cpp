// The shared torque-limit table: min(URDF effort, configured), one value per joint.
#include "model/torque_limits.hpp"

#include <string>

#include <gtest/gtest.h>

#include "model/model.hpp"

namespace icub::model {
namespace {

TEST(TorqueLimits, LegsKeepTheUrdfLimitsAndTheUpperBodyIsConfigured) {
  const Model& m = icub_model();
  for (const char* side : {"l_", "r_"}) {
    EXPECT_DOUBLE_EQ(m.torque_limit_Nm[joint_index(std::string(side) + "hip_pitch")], 55.5);
    for (const char* j : {"hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll"}) {
      EXPECT_DOUBLE_EQ(m.torque_limit_Nm[joint_index(std::string(side) + j)], 37.0) << side << j;
    }
  }
  for (const ConfiguredTorqueLimit& c : kConfiguredTorqueLimits) {
    const int j = joint_index(c.joint);
    ASSERT_GE(j, 0) << "configured limit for unknown joint " << c.joint;
    EXPECT_DOUBLE_EQ(m.torque_limit_Nm[j], std::min(c.limit_Nm, m.effort_limit_Nm[j])) << c.joint;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_GT(m.torque_limit_Nm[j], 0.0) << kJointNames[j];
    EXPECT_LE(m.torque_limit_Nm[j], 55.5)
        << kJointNames[j] << ": a placeholder limit leaked through";
  }
}

}  // namespace
}  // namespace icub::model
