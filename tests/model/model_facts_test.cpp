// Facts of the full reference URDF that the reduced model must keep (ICUB_REFERENCE_DIR).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/generated/icub_model_data.hpp"
#include "model/kinematics.hpp"

namespace icub::model {
namespace {

TEST(ModelFacts, JointOrderIsTheBalancingControllersOrder) {
  const char* expected[] = {"torso_pitch",     "torso_roll",     "torso_yaw",   "l_shoulder_pitch",
                            "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",     "r_shoulder_pitch",
                            "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",     "l_hip_pitch",
                            "l_hip_roll",      "l_hip_yaw",      "l_knee",      "l_ankle_pitch",
                            "l_ankle_roll",    "r_hip_pitch",    "r_hip_roll",  "r_hip_yaw",
                            "r_knee",          "r_ankle_pitch",  "r_ankle_roll"};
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

// ---- F/T sensors and placeholder inertias, straight from the generated arrays ----

int body_named(std::string_view name) {
  for (int b = 0; b < generated::kNumBodies; ++b) {
    if (name == generated::kBodies[b].name) return b;
  }
  return -1;
}

const RawFtSensor* ft_sensor(std::string_view name) {
  for (int k = 0; k < generated::kNumFtSensors; ++k) {
    if (name == generated::kFtSensors[k].name) return &generated::kFtSensors[k];
  }
  return nullptr;
}

const RawFrame* raw_frame(std::string_view name) {
  for (int k = 0; k < generated::kNumFrames; ++k) {
    if (name == generated::kFrames[k].name) return &generated::kFrames[k];
  }
  return nullptr;
}

const RawPlaceholderLink* placeholder(std::string_view link) {
  for (int k = 0; k < generated::kNumPlaceholderLinks; ++k) {
    if (link == generated::kPlaceholderLinks[k].link) return &generated::kPlaceholderLinks[k];
  }
  return nullptr;
}

double rot(const RawTransform& X, int r, int c) { return X.R[3 * r + c]; }

std::uint32_t bits(std::initializer_list<const char*> bodies) {
  std::uint32_t m = 0;
  for (const char* name : bodies) {
    const int b = body_named(name);
    EXPECT_GE(b, 0) << name;
    if (b >= 0) m |= std::uint32_t{1} << b;
  }
  return m;
}

TEST(ModelFacts, FtSensorsAreTheFourLegSensorsInOptionOrder) {
  ASSERT_EQ(generated::kNumFtSensors, 4);
  const char* names[] = {"l_foot_ft_sensor", "r_foot_ft_sensor", "l_leg_ft_sensor",
                         "r_leg_ft_sensor"};
  for (int k = 0; k < 4; ++k) EXPECT_STREQ(generated::kFtSensors[k].name, names[k]);
}

TEST(ModelFacts, FootFtSensorCarriesTheFootLinkOnly) {
  for (const char* side : {"l", "r"}) {
    const std::string s(side);
    const RawFtSensor* ft = ft_sensor(s + "_foot_ft_sensor");
    ASSERT_NE(ft, nullptr) << side;
    EXPECT_STREQ(ft->frame_link, (s + "_foot").c_str());
    EXPECT_EQ(ft->body, body_named(s + "_ankle_2"));
    EXPECT_EQ(ft->child_bodies, 0u);
    // The foot link's own <inertial>; the frames lumped with it (sole, skin, ...) are massless.
    EXPECT_DOUBLE_EQ(ft->mass, s == "l" ? 0.382968 : 0.382866);
    // Inertia rotated from the <inertial> frame: the trace is the URDF's ixx + iyy + izz.
    const double trace = ft->I_Com[0] + ft->I_Com[3] + ft->I_Com[5];
    if (s == "l") {
      EXPECT_NEAR(ft->p_SCom[0], 0.03366689999999999, 1e-15);
      EXPECT_NEAR(ft->p_SCom[1], -0.005373499999999989, 1e-15);
      EXPECT_NEAR(ft->p_SCom[2], -0.0011639999999999429, 1e-15);
      EXPECT_NEAR(trace, 0.00121242 + 0.00141712 + 0.000273846, 1e-15);
    }
  }
  // The sensor frame is the l_foot_ft frame (identity joint below l_foot).
  const RawFtSensor& ft = *ft_sensor("l_foot_ft_sensor");
  const RawFrame& f = *raw_frame("l_foot_ft");
  EXPECT_EQ(f.body, ft.body);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(f.X_BF.R[i], ft.X_BS.R[i], 1e-15) << i;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.X_BF.p[i], ft.X_BS.p[i], 1e-15) << i;
}

TEST(ModelFacts, FootFtSensorFrameIsTheSoleFlippedAboutX) {
  for (const char* side : {"l", "r"}) {
    const std::string s(side);
    const RawFtSensor& ft = *ft_sensor(s + "_foot_ft_sensor");
    const RawFrame& sole = *raw_frame(s + "_sole");
    ASSERT_EQ(sole.body, ft.body) << side;
    // R_sole^T R_sensor = diag(1, -1, -1): 180 deg about x, so the sensor z points down.
    const double expected[3][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        double v = 0.0;
        for (int k = 0; k < 3; ++k) v += rot(sole.X_BF, k, r) * rot(ft.X_BS, k, c);
        EXPECT_NEAR(v, expected[r][c], 1e-12) << side << " (" << r << ", " << c << ")";
      }
    }
    // Origin at (-0.0035, 0, +0.004) in the sole frame: 4 mm above the sole, 3.5 mm behind.
    const double expected_p[3] = {-0.0035, 0.0, 0.004};
    for (int r = 0; r < 3; ++r) {
      double v = 0.0;
      for (int k = 0; k < 3; ++k) v += rot(sole.X_BF, k, r) * (ft.X_BS.p[k] - sole.X_BF.p[k]);
      EXPECT_NEAR(v, expected_p[r], 1e-12) << side << " " << r;
    }
  }
}

TEST(ModelFacts, LegFtSensorsCarryTheLowerLegs) {
  for (const char* side : {"l", "r"}) {
    const std::string s(side);
    const RawFtSensor& ft = *ft_sensor(s + "_leg_ft_sensor");
    EXPECT_STREQ(ft.frame_link, (s + "_hip_3").c_str());
    EXPECT_EQ(ft.body, body_named(s + "_hip_2"));
    EXPECT_EQ(ft.child_bodies, bits({(s + "_upper_leg").c_str(), (s + "_lower_leg").c_str(),
                                     (s + "_ankle_1").c_str(), (s + "_ankle_2").c_str()}))
        << side;
    EXPECT_DOUBLE_EQ(ft.mass, 0.126212);  // the hip_3 link (a placeholder inertia)
    EXPECT_NE(placeholder(s + "_hip_3"), nullptr);
    const RawFrame& f = *raw_frame(s + "_leg_ft");
    EXPECT_EQ(f.body, ft.body);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(f.X_BF.R[i], ft.X_BS.R[i], 1e-15) << i;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.X_BF.p[i], ft.X_BS.p[i], 1e-15) << i;
  }
}

// child_bodies is exactly the set of bodies with an ancestor hung from the sensor's child side:
// every marked body's parent is marked or is the sensor's body, and the marked set is closed
// under children.
TEST(ModelFacts, FtSensorChildBodiesAreSubtrees) {
  for (int k = 0; k < generated::kNumFtSensors; ++k) {
    const RawFtSensor& ft = generated::kFtSensors[k];
    EXPECT_EQ((ft.child_bodies >> ft.body) & 1u, 0u) << ft.name;
    for (int b = 1; b < generated::kNumBodies; ++b) {
      const int parent = generated::kBodies[b].parent;
      const bool marked = ((ft.child_bodies >> b) & 1u) != 0;
      const bool parent_marked = ((ft.child_bodies >> parent) & 1u) != 0;
      if (parent_marked) {
        EXPECT_TRUE(marked) << ft.name << " body " << b;
      }
      if (marked && !parent_marked) {
        EXPECT_EQ(parent, ft.body) << ft.name << " body " << b;
      }
    }
  }
}

// The foot body is the ankle_2 link (a placeholder) plus the foot below the sensor: masses and
// first moments of the two arrays add up to the lumped body.
TEST(ModelFacts, AnkleBodyIsPlaceholderPlusFootSensorChildSide) {
  const RawFtSensor& ft = *ft_sensor("l_foot_ft_sensor");
  const RawPlaceholderLink& ankle = *placeholder("l_ankle_2");
  const RawBody& body = generated::kBodies[ft.body];
  EXPECT_EQ(ankle.body, ft.body);
  EXPECT_NEAR(body.mass, ankle.mass + ft.mass, 1e-15);
  for (int r = 0; r < 3; ++r) {
    double p_B = ft.X_BS.p[r];
    for (int c = 0; c < 3; ++c) p_B += rot(ft.X_BS, r, c) * ft.p_SCom[c];
    EXPECT_NEAR(body.mass * body.p_BCom[r], ankle.mass * ankle.p_BCom[r] + ft.mass * p_B, 1e-15)
        << r;
  }
}

TEST(ModelFacts, PlaceholderInertiasAreTheEighteenGazeboLinks) {
  // link -> body it is lumped into (itself for the links that are bodies).
  std::vector<std::pair<std::string, std::string>> expected = {{"neck_1", "chest"},
                                                               {"neck_2", "chest"}};
  for (const std::string s : {"l", "r"}) {
    for (const char* own : {"_ankle_2", "_shoulder_1", "_shoulder_2", "_shoulder_3", "_elbow_1"})
      expected.emplace_back(s + own, s + own);
    expected.emplace_back(s + "_hip_3", s + "_hip_2");
    expected.emplace_back(s + "_wrist_1", s + "_elbow_1");
    expected.emplace_back(s + "_hand", s + "_elbow_1");
  }
  ASSERT_EQ(expected.size(), 18u);
  ASSERT_EQ(generated::kNumPlaceholderLinks, 18);
  for (int k = 1; k < generated::kNumPlaceholderLinks; ++k) {
    EXPECT_LT(std::string_view(generated::kPlaceholderLinks[k - 1].link),
              std::string_view(generated::kPlaceholderLinks[k].link));
  }
  for (const auto& [link, body] : expected) {
    const RawPlaceholderLink* p = placeholder(link);
    ASSERT_NE(p, nullptr) << link;
    EXPECT_EQ(p->body, body_named(body)) << link;
    EXPECT_EQ(p->I_diag, 0.01) << link;
  }
  EXPECT_DOUBLE_EQ(placeholder("l_hand")->mass, 0.247806);
  EXPECT_DOUBLE_EQ(placeholder("neck_1")->mass, 0.125793);
  // A one-link body keeps the link's CoM exactly.
  const RawPlaceholderLink& sh = *placeholder("r_shoulder_1");
  const RawBody& b = generated::kBodies[sh.body];
  ASSERT_EQ(b.mass, sh.mass);
  for (int r = 0; r < 3; ++r) EXPECT_EQ(b.p_BCom[r], sh.p_BCom[r]);
}

// Each placeholder is an isotropic 0.01 E inside its body; the rest of the body is positive
// semi-definite, so every diagonal moment of the body is at least the sum of its placeholders.
TEST(ModelFacts, BodyInertiasContainTheirPlaceholders) {
  for (int b = 0; b < generated::kNumBodies; ++b) {
    double sum = 0.0;
    for (int k = 0; k < generated::kNumPlaceholderLinks; ++k) {
      if (generated::kPlaceholderLinks[k].body == b) sum += generated::kPlaceholderLinks[k].I_diag;
    }
    const double* I = generated::kBodies[b].I_Com;
    for (double moment : {I[0], I[3], I[5]}) {
      EXPECT_GE(moment, sum - 1e-15) << generated::kBodies[b].name;
    }
  }
}

}  // namespace
}  // namespace icub::model
