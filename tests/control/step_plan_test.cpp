// The support polygon (control/support_polygon.hpp) and the stepping decision
// (control/step_plan.hpp): hull and distances by hand, the decision's sides and mirror symmetry.
#include "control/step_plan.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "control/contact_wrench_problem.hpp"
#include "control/support_polygon.hpp"

namespace icub::control {
namespace {

constexpr model::FootRectangle kRect{-0.05, 0.10, -0.02, 0.02};
// The feet side by side, 0.14 m apart (left at +y), heading along x.
const std::array<PlanarPose, 2> kSoles{PlanarPose{{0.0, 0.07}, 0.0}, PlanarPose{{0.0, -0.07}, 0.0}};

TEST(SupportPolygon, HullOfTwoFeetIsTheirBoundingBoxWhenParallel) {
  const SupportPolygon p = support_polygon(kRect, kSoles, {true, true});
  ASSERT_EQ(p.size, 4);
  // Inside: the middle of the feet, 0.02 m from the nearest edges (front/back 0.075 away,
  // sides 0.09 away): minus the nearest edge's distance.
  EXPECT_NEAR(outside_distance(p, {0.025, 0.0}), -0.075, 1e-12);
  EXPECT_NEAR(outside_distance(p, {0.0, 0.0}), -0.05, 1e-12);
  // Outside: beyond the right foot's outer edge (y = -0.09) and in front of the toes (x = 0.1).
  Eigen::Vector2d nearest;
  EXPECT_NEAR(outside_distance(p, {0.0, -0.12}, &nearest), 0.03, 1e-12);
  EXPECT_NEAR((nearest - Eigen::Vector2d(0.0, -0.09)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(outside_distance(p, {0.13, 0.13}), std::hypot(0.03, 0.04), 1e-12);
}

TEST(SupportPolygon, OneFootIsItsRectangleMirroredForTheRight) {
  constexpr model::FootRectangle asym{-0.05, 0.10, -0.01, 0.03};  // outer side wider
  const SupportPolygon left = support_polygon(asym, kSoles, {true, false});
  const SupportPolygon right = support_polygon(asym, kSoles, {false, true});
  ASSERT_EQ(left.size, 4);
  ASSERT_EQ(right.size, 4);
  // 0.05 beyond each foot's outer side lies 0.02 outside it; 0.05 toward the inner side, 0.04.
  EXPECT_NEAR(outside_distance(left, {0.0, 0.07 + 0.05}), 0.02, 1e-12);
  EXPECT_NEAR(outside_distance(right, {0.0, -0.07 - 0.05}), 0.02, 1e-12);
  EXPECT_NEAR(outside_distance(left, {0.0, 0.07 - 0.05}), 0.04, 1e-12);
  EXPECT_NEAR(outside_distance(right, {0.0, -0.07 + 0.05}), 0.04, 1e-12);
}

TEST(SupportPolygon, InvalidInputsAreEmpty) {
  std::array<PlanarPose, 2> soles = kSoles;
  soles[0].p_W.x() = std::nan("");
  EXPECT_EQ(support_polygon(kRect, soles, {true, true}).size, 0);
  EXPECT_EQ(support_polygon(kRect, kSoles, {false, false}).size, 0);
  EXPECT_TRUE(std::isinf(outside_distance(SupportPolygon{}, {0.0, 0.0})));
}

StepPlanInputs two_feet(const Eigen::Vector2d& icp) {
  StepPlanInputs in;
  in.icp_W = icp;
  in.omega0 = 4.2;
  in.rectangle_left_sole = kRect;
  in.soles = kSoles;
  in.step_time_s = 0.55 + 0.1;
  return in;
}

Eigen::Vector2d mirrored(const Eigen::Vector2d& p) { return {p.x(), -p.y()}; }

TEST(StepPlan, ForwardFromTwoFeetStepsAfterAWeightShiftWhenTheStepIsQuick) {
  // The ICP 5 mm in front of the toes, between the feet; T 0.3 s plus the 0.1 s lead.
  StepPlanInputs in = two_feet({0.105, 0.0});
  in.step_time_s = 0.3 + 0.1;
  const StepPlan p = plan_step(in);
  EXPECT_TRUE(p.step);
  EXPECT_NEAR(p.excess_now_m, 0.005, 1e-12);
  // The shift to the inner edge: the CoP on the swing foot's outer edge 0.08 m from the middle,
  // the inner edge 0.03 m beyond it: ln(0.13 / 0.08) / 4.2.
  EXPECT_NEAR(p.shift_s, std::log(0.13 / 0.08) / 4.2, 1e-9);
  EXPECT_LE(p.excess_step_m, 0.0);             // captured
  EXPECT_GT(p.placement.target.p_W.x(), 0.1);  // the swing foot lands in front
  // At T 0.55 s the ICP diverges 2.4 times as much before touchdown: the step's bound falls below
  // balancing alone's (the leg's 0.2 m reach is worth 0.2 / e^{w 0.815} = 7 mm of ICP now, less
  // than the 1 cm the CoP keeps from the edges), so there is no step.
  in.step_time_s = 0.55 + 0.1;
  const StepPlan slow = plan_step(in);
  EXPECT_FALSE(slow.step);
  EXPECT_GT(slow.excess_step_m, slow.excess_balance_m);
}

TEST(StepPlan, LateralFromTwoFeetBalancesAlone) {
  // The ICP beyond the right foot's outer edge: the left foot cannot cross to it, and standing on
  // the left foot the ICP cannot be shifted over it (it lies beyond the right foot's CoP).
  const StepPlan p = plan_step(two_feet({0.025, -0.11}));
  EXPECT_FALSE(p.step);
  EXPECT_GT(p.excess_now_m, 0.0);
}

TEST(StepPlan, IsMirrorSymmetric) {
  for (const Eigen::Vector2d& icp :
       {Eigen::Vector2d(0.13, 0.01), Eigen::Vector2d(-0.09, 0.03), Eigen::Vector2d(0.12, 0.08)}) {
    const StepPlan a = plan_step(two_feet(icp));
    const StepPlan b = plan_step(two_feet(mirrored(icp)));
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.stance, model::other(b.stance));
    EXPECT_NEAR(a.shift_s, b.shift_s, 1e-12);
    EXPECT_NEAR(a.excess_step_m, b.excess_step_m, 1e-12);
    EXPECT_NEAR((a.placement.swing_sole_W - mirrored(b.placement.swing_sole_W)).norm(), 0.0, 1e-12);
  }
}

TEST(StepPlan, OneFootStepsTowardTheSwingSideOnlyOnTheStanceSide) {
  StepPlanInputs in = two_feet({0.025, 0.07 - 0.04});  // on the left foot, ICP toward the right
  in.on_ground = {true, false};
  const StepPlan out = plan_step(in);
  EXPECT_TRUE(out.step);
  EXPECT_EQ(out.stance, model::Foot::kLeft);
  EXPECT_DOUBLE_EQ(out.shift_s, 0.0);
  // The ICP beyond the stance foot's outer side: the right foot cannot cross; no step.
  in.icp_W = {0.025, 0.07 + 0.04};
  EXPECT_FALSE(plan_step(in).step);
  // Mirrored: on the right foot.
  in.on_ground = {false, true};
  in.icp_W = {0.025, -0.07 + 0.04};
  const StepPlan m = plan_step(in);
  EXPECT_TRUE(m.step);
  EXPECT_EQ(m.stance, model::Foot::kRight);
  in.icp_W = {0.025, -0.07 - 0.04};
  EXPECT_FALSE(plan_step(in).step);
}

}  // namespace
}  // namespace icub::control
