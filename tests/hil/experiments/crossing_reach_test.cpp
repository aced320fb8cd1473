// How far a crossing step could reach (hil/experiments/crossing_reach.hpp): the one-foot posture
// within the limits and mirrored between the feet; the nearest pair of bodies on hand-placed
// shapes; the reach for both stances (agreeing to 1 mm), at the reported pose the legs >= 1 cm
// apart and 1 mm further < 1 cm; the foot boxes' hand value where they limit; the sweep's line.
//
// Found (thigh 0.05 m, shank 0.045 m, docs/decisions.md): no crossing step fits. At x = 0 the
// swing sole stays 0.101 m on its own side of the stance sole's line, the shanks nearest; the
// best is 0.072 m at x = +0.075 m, where only the foot boxes' 1 cm keeps them apart.
#include "hil/experiments/crossing_reach.hpp"

#include <chrono>
#include <cmath>

#include <gtest/gtest.h>

#include "control/controller_config.hpp"
#include "model/kinematics.hpp"

namespace icub::hil {
namespace {

using model::Foot;
using model::Vec3;

const model::Model& icub() { return model::icub_model(); }

TEST(CrossingReach, TheOneFootPostureIsWithinTheLimitsAndMirrored) {
  const control::ControllerConfig c;
  const OneFootPosture l = one_foot_posture(icub(), c.sequence, Foot::kLeft);
  const OneFootPosture r = one_foot_posture(icub(), c.sequence, Foot::kRight);
  ASSERT_TRUE(l.valid);
  ASSERT_TRUE(r.valid);
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_GE(l.q[j], icub().q_lower_rad[j]) << model::kJointNames[j];
    EXPECT_LE(l.q[j], icub().q_upper_rad[j]) << model::kJointNames[j];
  }
  // The pelvis over the stance foot, past its sole's origin toward the outer side (the left
  // sole's +y): the swing leg's weight stays on the other side. Mirrored to 0.1 mm, the model's
  // masses are not quite.
  EXPECT_NEAR(l.X_SRoot.p.x(), r.X_SRoot.p.x(), 2e-4);
  EXPECT_NEAR(l.X_SRoot.p.y(), -r.X_SRoot.p.y(), 2e-4);
  EXPECT_NEAR(l.X_SRoot.p.z(), r.X_SRoot.p.z(), 2e-4);
  EXPECT_GT(l.X_SRoot.p.y(), 0.0);
  // The stance leg's joints nearly the same for either foot (the legs mirror each other).
  const control::LegIk ik(icub());
  EXPECT_LT((ik.leg_values(Foot::kLeft, l.q) - ik.leg_values(Foot::kRight, r.q)).norm(), 2e-3);
}

TEST(CrossingReach, TheNearestPairOfBodiesOnHandPlacedShapes) {
  LegShapes s;
  // Vertical legs 0.3 m apart in y, the right one 0.1 m lower, with feet boxes 2 mm thick.
  for (const Foot f : {Foot::kLeft, Foot::kRight}) {
    const auto i = static_cast<std::size_t>(f);
    const double y = f == Foot::kLeft ? 0.15 : -0.15, z = f == Foot::kLeft ? 0.0 : -0.1;
    s.thigh[i] = {Vec3(0, y, 0.9 + z), Vec3(0, y, 0.5 + z)};
    s.shank[i] = {Vec3(0, y, 0.5 + z), Vec3(0, y, 0.1 + z)};
    s.foot[i] = {model::Se3{model::Mat3::Identity(), Vec3(0.03, y, 0.001 + z)},
                 Vec3(0.08, 0.036, 0.001)};
  }
  // The left shank bent across toward the right leg, its end at (0, -0.064, 0.05).
  s.shank[0] = {Vec3(0, 0.15, 0.5), Vec3(0, -0.064, 0.05)};
  const LegsClearance c = legs_clearance(s);
  // Its end beside the right shank (y = -0.15, z in [0, 0.4]): 0.086 m between the axes, less
  // both radii (they overlap).
  EXPECT_NEAR(c.distance_m, 0.086 - 2.0 * kShankRadius_m, 1e-9);
  EXPECT_EQ(body_name(c.a), "left shank");
  EXPECT_EQ(body_name(c.b), "right shank");
  // The right leg's capsules taken away: the right foot box is nearest, its inner top edge
  // (y = -0.114, z = -0.098) 0.05 m beside and 0.148 m below the shank's end.
  s.thigh[1] = s.shank[1] = {Vec3(0, -1, 0.5), Vec3(0, -1, 0.1)};
  const LegsClearance f = legs_clearance(s);
  EXPECT_NEAR(f.distance_m, std::hypot(0.05, 0.148) - kShankRadius_m, 1e-9);
  EXPECT_EQ(body_name(f.a), "left shank");
  EXPECT_EQ(body_name(f.b), "right foot box");
}

TEST(CrossingReach, BothStancesAgreeAndTheReportedPoseIsTheEdge) {
  const auto start = std::chrono::steady_clock::now();
  const control::ControllerConfig c;
  const CrossingReachConfig config;
  CrossingReachAnalysis left(icub(), one_foot_posture(icub(), c.sequence, Foot::kLeft), config);
  CrossingReachAnalysis right(icub(), one_foot_posture(icub(), c.sequence, Foot::kRight), config);
  const CrossingReach l = left.run(), r = right.run();
  ASSERT_TRUE(l.valid && r.valid);
  ASSERT_EQ(l.at.size(), 9u);  // x = -0.1 ... 0.1 in 0.025
  ASSERT_EQ(r.at.size(), l.at.size());
  EXPECT_EQ(l.at[l.at_zero].x_m, 0.0);
  for (std::size_t k = 0; k < l.at.size(); ++k) {
    const ReachAtX& a = l.at[k];
    SCOPED_TRACE(testing::Message() << "x = " << a.x_m);
    ASSERT_TRUE(std::isfinite(a.reach_m));
    EXPECT_NEAR(a.reach_m, r.at[k].reach_m, 1e-3);
    EXPECT_EQ(a.limit, ReachLimit::kClearance);
    EXPECT_EQ(r.at[k].limit, a.limit);
    EXPECT_EQ(a.beyond.a.body, r.at[k].beyond.a.body);
    EXPECT_EQ(a.beyond.b.body, r.at[k].beyond.b.body);
    // A few centimetres on the swing foot's own side: no crossing step fits.
    EXPECT_LT(a.reach_m, 0.0);
    EXPECT_GT(a.reach_m, -0.15);
    for (CrossingReachAnalysis* an : {&left, &right}) {
      const PlacementCheck at = an->check(a.x_m, a.reach_m);
      EXPECT_TRUE(at.fits);
      EXPECT_GE(at.clearance.distance_m, 0.01);
      const PlacementCheck further = an->check(a.x_m, a.reach_m + 0.001);
      EXPECT_FALSE(further.fits);
      if (further.ik == control::LegIkStatus::kConverged) {
        EXPECT_LT(further.clearance.distance_m, 0.01);
      }
    }
  }
  // At x = 0 the shanks limit it, about 0.10 m on the swing foot's side.
  const ReachAtX& z = l.at[l.at_zero];
  EXPECT_NEAR(z.reach_m, -0.101, 0.003);
  EXPECT_EQ(z.beyond.a.body, LegBody::kShank);
  EXPECT_EQ(z.beyond.b.body, LegBody::kShank);
  // The best: the foot boxes 1 cm apart side by side (they overlap fore and aft), by hand
  // -(0.031 + 0.031 + 0.01) m: the inner edges lie 0.031 m from each sole's origin.
  const ReachAtX& b = l.at[l.best];
  EXPECT_NEAR(b.reach_m, -(0.031 + 0.031 + 0.01), config.resolution_m + 1e-9);
  EXPECT_EQ(b.beyond.a.body, LegBody::kFootBox);
  EXPECT_EQ(b.beyond.b.body, LegBody::kFootBox);
  EXPECT_NEAR(r.at[r.best].reach_m, b.reach_m, 1e-3);
  EXPECT_EQ(r.at[r.best].x_m, b.x_m);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(CrossingReach, TheSweepsLineSaysTheReachThePairAndThePlacement) {
  const control::ControllerConfig c;
  const std::string l = crossing_reach_summary(icub(), c, Foot::kLeft);
  EXPECT_EQ(l.rfind("left: crossing reach -0.10", 0), 0u) << l;
  EXPECT_NE(l.find("at x = 0, limited by right shank - left shank"), std::string::npos) << l;
  EXPECT_NE(l.find("best -0.072 m"), std::string::npos) << l;
  EXPECT_NE(l.find("right foot box - left foot box"), std::string::npos) << l;
  EXPECT_NE(l.find("legs >= 1 cm apart"), std::string::npos) << l;
  EXPECT_NE(l.find("the placement forbids crossing (min_lateral_offset_m 0.1 m"), std::string::npos)
      << l;
  const std::string r = crossing_reach_summary(icub(), c, Foot::kRight);
  EXPECT_EQ(r.rfind("right: crossing reach -0.10", 0), 0u) << r;
  EXPECT_NE(r.find("limited by left shank - right shank"), std::string::npos) << r;
  control::ControllerConfig crossing = c;
  crossing.step.limits.allow_crossing = true;
  EXPECT_NE(crossing_reach_summary(icub(), crossing, Foot::kLeft)
                .find("the placement allows crossing (allow_crossing)"),
            std::string::npos);
}

}  // namespace
}  // namespace icub::hil
