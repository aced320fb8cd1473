// Facts of the full reference URDF that the reduced model must keep (shared/reference/icub).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"

namespace icub::model {
namespace {

TEST(ModelFacts, JointOrderIsTheBalancingControllersOrder) {
  const char* expected[] = {"torso_pitch", "torso_roll", "torso_yaw", "l_shoulder_pitch",
                            "l_shoulder_roll", "l_shoulder_yaw", "l_elbow", "r_shoulder_pitch",
                            "r_shoulder_roll", "r_shoulder_yaw", "r_elbow", "l_hip_pitch",
                            "l_hip_roll", "l_hip_yaw", "l_knee", "l_ankle_pitch", "l_ankle_roll",
                            "r_hip_pitch", "r_hip_roll", "r_hip_yaw", "r_knee", "r_ankle_pitch",
                            "r_ankle_roll"};
  ASSERT_EQ(kNumJoints, 23);
  ASSERT_EQ(kNq, 30);
  ASSERT_EQ(kNv, 29);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_STREQ(kJointNames[j], expected[j]) << "joint " << j;
    EXPECT_EQ(joint_index(expected[j]), j);
  }
  EXPECT_EQ(joint_index("neck_pitch"), -1);
}

TEST(ModelFacts, TotalMassIsTheFullUrdfs) {
  const Model& m = icub_model();
  EXPECT_NEAR(m.total_mass_kg, 33.0617, 5e-5);
  Data d;
  forward_kinematics(m, d, neutral_configuration());
  centroidal_map(m, d);
  EXPECT_NEAR(d.mass_kg, m.total_mass_kg, 1e-12);
}

TEST(ModelFacts, ComHeightAboveSolesAtZero) {
  const Model& m = icub_model();
  Data d;
  forward_kinematics(m, d, neutral_configuration());
  center_of_mass(m, d);
  const Se3& l = frame_pose(d, Frame::kLeftSole);
  const Se3& r = frame_pose(d, Frame::kRightSole);
  EXPECT_NEAR(l.p.z(), r.p.z(), 1e-12);
  EXPECT_NEAR(d.p_WCom.z() - l.p.z(), 0.5427, 5e-5);
  // 4.8 mm behind the sole origin (sole x is forward).
  EXPECT_NEAR((l.R.transpose() * (d.p_WCom - l.p)).x(), -0.0048, 1e-4);
  EXPECT_NEAR((l.p - r.p).norm(), 0.1403, 5e-5);
}

TEST(ModelFacts, SoleFramesAreZUpXForwardAndBelowTheAnkles) {
  const Model& m = icub_model();
  Data d;
  forward_kinematics(m, d, neutral_configuration());
  // Root frame is x backward, z up: soles are x forward (= -x root), z up.
  for (Frame f : {Frame::kLeftSole, Frame::kRightSole}) {
    const Se3& X = frame_pose(d, f);
    EXPECT_NEAR(X.R.col(2).dot(Vec3::UnitZ()), 1.0, 1e-9);
    EXPECT_NEAR(X.R.col(0).dot(-Vec3::UnitX()), 1.0, 1e-9);
  }
  // The ankle roll axis passes 0.0645 m above the sole origin.
  const int ankle_roll = body_of_joint(joint_index("l_ankle_roll"));
  const Vec3 p_ankle = d.X_WB[ankle_roll].p;
  const Vec3 z_ankle = d.X_WB[ankle_roll].R.col(2);
  const Vec3 to_sole = frame_pose(d, Frame::kLeftSole).p - p_ankle;
  const Vec3 perpendicular = to_sole - to_sole.dot(z_ankle) * z_ankle;
  EXPECT_NEAR(perpendicular.norm(), 0.0645, 1e-4);
}

TEST(ModelFacts, LegLimitsAndEfforts) {
  const Model& m = icub_model();
  constexpr double kDeg = std::numbers::pi / 180.0;
  struct Limit {
    const char* name;
    double lo, hi, effort;
  };
  const Limit legs[] = {{"hip_pitch", -45, 134, 55.5}, {"hip_roll", -20, 120, 37},
                        {"hip_yaw", -80, 80, 37},      {"knee", -124, 4, 37},
                        {"ankle_pitch", -35, 35, 37},  {"ankle_roll", -25, 25, 37}};
  for (const char* side : {"l_", "r_"}) {
    for (const Limit& l : legs) {
      const int j = joint_index(std::string(side) + l.name);
      ASSERT_GE(j, 0) << side << l.name;
      EXPECT_NEAR(m.q_lower_rad[j], l.lo * kDeg, 1e-6) << side << l.name;
      EXPECT_NEAR(m.q_upper_rad[j], l.hi * kDeg, 1e-6) << side << l.name;
      EXPECT_DOUBLE_EQ(m.effort_limit_Nm[j], l.effort) << side << l.name;
    }
  }
}

}  // namespace
}  // namespace icub::model
