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

StepPlanInputs on_left_foot(const Eigen::Vector2d& icp) {
  StepPlanInputs in = two_feet(icp);
  in.on_ground = {true, false};
  in.step_time_s = 0.3;  // T 0.3 s, no lead: the second step worth a few millimetres
  return in;
}

// On one foot the QP's outer CoP bound lies further out (outer_widen_m): the one-foot support and
// the swing's CoP use it, two feet do not. Toward a foot's outer side no step moves the support's
// edge out (the other foot cannot cross), so none is taken from one foot or two, though standing
// on the outer foot alone would reach 2 cm further; ahead of the toes, 1 cm to the outer side, a
// forward step does move it, and the plan steps.
TEST(StepPlan, NoStepWhereNoStepMovesTheSupportTowardTheIcp) {
  for (const double T : {0.3, 0.55}) {
    SCOPED_TRACE(T);
    StepPlanInputs in = two_feet({0.025, 0.07 + 0.02 + 0.008});
    in.outer_widen_m = 0.02;
    in.step_time_s = T + 0.1;
    EXPECT_NEAR(plan_step(in).excess_now_m, 0.008, 1e-12);
    EXPECT_FALSE(plan_step(in).step);
    in.icp_W = mirrored(in.icp_W);
    EXPECT_FALSE(plan_step(in).step);
    in = on_left_foot({0.025, 0.07 + 0.04 + 0.008});
    in.outer_widen_m = 0.02;
    in.step_time_s = T;
    EXPECT_NEAR(plan_step(in).excess_now_m, 0.008, 1e-12);
    EXPECT_FALSE(plan_step(in).step);
  }
  StepPlanInputs in = on_left_foot({0.105, 0.07 + 0.01});
  in.outer_widen_m = 0.02;
  const StepPlan p = plan_step(in);
  EXPECT_TRUE(p.step);
  EXPECT_GT(p.placement.target.p_W.x(), 0.1);
}

TEST(StepPlan, ForwardOneStepCapturesByMovingTheIcpTowardTheSwingFoot) {
  // On the left foot the ICP ahead of the toes on the foot's line: the swing foot lands at least
  // 0.1 m to the right, so the capture point must be brought toward it by the CoP on the outer
  // edge through the swing (the nearest CoP would leave it on the line, outside the new support).
  const StepPlan near = plan_step(on_left_foot({0.105, 0.07}));
  EXPECT_TRUE(near.step);
  EXPECT_EQ(near.steps_to_capture, 1);
  EXPECT_EQ(near.planned_steps, 1);
  EXPECT_LT(near.placement.capture_point_W.y(), 0.05);
  const Eigen::Vector2d o(0.025, 0.07), u(1.0, 0.0);
  const StepPlanInputs in = on_left_foot(o);
  EXPECT_NEAR(capturable_distance_m(in, o, u, 0), 0.075, 1e-4);  // the rectangle's front edge
  EXPECT_GT(capturable_distance_m(in, o, u, 1), 0.075 + 0.005);
}

TEST(StepPlan, ForwardFromTwoFeetASecondStepCapturesWhatOneCannot) {
  // T 0.3 s, no lead: the second step lands 0.2 m further about 0.75 s later, worth a couple of
  // millimetres of ICP now (Koolen's 0.2 e^{-4.2 x 0.75} = 8.6 mm, less the double support's
  // and the weight shift's divergence).
  StepPlanInputs in = two_feet({0.025, 0.0});
  in.step_time_s = 0.3;
  const Eigen::Vector2d o(0.025, 0.0), u(1.0, 0.0);
  const double d0 = capturable_distance_m(in, o, u, 0);
  const double d1 = capturable_distance_m(in, o, u, 1);
  const double d2 = capturable_distance_m(in, o, u, 2);
  const double d3 = capturable_distance_m(in, o, u, 3);
  EXPECT_NEAR(d0, 0.075, 1e-4);
  EXPECT_GT(d1, d0 + 0.015);
  EXPECT_GT(d2, d1 + 0.001);
  EXPECT_GE(d3, d2);
  in.icp_W = o + 0.5 * (d1 + d2) * u;
  const StepPlan two = plan_step(in);
  EXPECT_TRUE(two.step);
  EXPECT_EQ(two.steps_to_capture, 2);
  EXPECT_GT(two.excess_after_m[0], 0.0);
  EXPECT_LE(two.excess_after_m[1], 0.0);
  // Beyond every plan of three: the best-effort first step still goes, nothing captures.
  in.icp_W = o + (d3 + 0.01) * u;
  const StepPlan none = plan_step(in);
  EXPECT_TRUE(none.step);
  EXPECT_EQ(none.steps_to_capture, 0);
  EXPECT_EQ(none.planned_steps, 3);
  EXPECT_GT(none.excess_after_m[2], 0.0);
  // Sideways from two feet no step adds to the feet's own support.
  const Eigen::Vector2d side(0.0, -1.0);
  EXPECT_NEAR(capturable_distance_m(in, o, side, 3), capturable_distance_m(in, o, side, 0), 1e-4);
}

TEST(StepPlan, SidewaysTheSecondStepAddsNothing) {
  // On the left foot, pushed toward the right: the left foot's second step cannot pass the right
  // foot (no crossing), so two steps capture no more than one; the right foot's third lands
  // more than a second after the push, worth less than 0.1 mm.
  const Eigen::Vector2d o(0.025, 0.07), u(0.0, -1.0);
  const StepPlanInputs in = on_left_foot(o);
  const double d1 = capturable_distance_m(in, o, u, 1);
  const double d2 = capturable_distance_m(in, o, u, 2);
  const double d3 = capturable_distance_m(in, o, u, 3);
  EXPECT_GT(d1, 0.02 + 0.04);  // the rectangle's inner edge, and the step
  EXPECT_NEAR(d2, d1, 1e-4);
  EXPECT_GE(d3, d2);
  // Mirrored on the right foot, the same distances.
  StepPlanInputs m = in;
  m.on_ground = {false, true};
  const Eigen::Vector2d om = mirrored(o), um = mirrored(u);
  EXPECT_NEAR(capturable_distance_m(m, om, um, 1), d1, 1e-4);
  EXPECT_NEAR(capturable_distance_m(m, om, um, 3), d3, 1e-4);
}

TEST(StepPlan, CapturableDistanceOfAnOriginOutsideTheSupportIsNaN) {
  const StepPlanInputs in = on_left_foot({0.025, 0.07});
  EXPECT_TRUE(std::isnan(capturable_distance_m(in, {1.0, 1.0}, {1.0, 0.0}, 3)));
}

}  // namespace
}  // namespace icub::control
