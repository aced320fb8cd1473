// The bounds J0, J1, J2 (hil/experiments/push_bounds.hpp) against hand values, on feet side by
// side (sole origins 0.14 m apart, the default control rectangle [-0.05, 0.10] x [-0.02, 0.02],
// the one-foot CoM target 2.5 cm forward of the sole origin): forward from one foot each step
// gains the leg's forward reach (0.2 m); sideways from the left foot the first gains the largest
// step (0.3 m) and the second nothing (the other foot cannot cross); sideways from two feet no
// step gains and J1 = J2 = J0; forward from two feet the weight shift's time counts.
#include "hil/experiments/push_bounds.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

constexpr double kMass = 33.0, kOmega0 = 4.2;
constexpr double kTol = 1e-12;

BoundsSupport feet(bool two_feet, model::Foot stance = model::Foot::kLeft) {
  BoundsSupport s;
  s.two_feet = two_feet;
  s.stance = stance;
  s.soles[0] = control::PlanarPose{Eigen::Vector2d(0.0, 0.07), 0.0};
  s.soles[1] = control::PlanarPose{Eigen::Vector2d(0.0, -0.07), 0.0};
  s.com_target_W = Eigen::Vector2d(0.025, 0.0);
  return s;
}

double bound(double r, double d1, double t1, double d2, double t2) {
  return kMass * kOmega0 * (r + d1 * std::exp(-kOmega0 * t1) + d2 * std::exp(-kOmega0 * t2));
}

TEST(PushBounds, ForwardFromOneFootEachStepGainsTheLegsForwardReach) {
  const control::ControllerConfig c;
  const double T = c.step.swing.step_time_s;
  const PushBounds b = push_bounds(c, feet(false), kMass, kOmega0, {1.0, 0.0});
  EXPECT_NEAR(b.r_max_m, 0.075, kTol);
  EXPECT_NEAR(b.gain_m[0], 0.2, kTol);
  EXPECT_NEAR(b.gain_m[1], 0.2, kTol);
  EXPECT_TRUE(b.steps);
  EXPECT_DOUBLE_EQ(b.time_s[0], T);
  EXPECT_DOUBLE_EQ(b.time_s[1], 2.0 * T + 0.1 + 0.05);  // + min_double_support_s + unload_s
  EXPECT_NEAR(b.j0_Ns, kMass * kOmega0 * 0.075, 1e-9);
  EXPECT_NEAR(b.j1_Ns, bound(0.075, 0.2, T, 0.0, 0.0), 1e-9);
  EXPECT_NEAR(b.j2_Ns, bound(0.075, 0.2, T, 0.2, 2.0 * T + 0.15), 1e-9);
  EXPECT_LT(b.j0_Ns, b.j1_Ns);
  EXPECT_LT(b.j1_Ns, b.j2_Ns);
}

TEST(PushBounds, SidewaysFromTheLeftFootOnlyTheFirstStepGains) {
  const control::ControllerConfig c;
  const double T = c.step.swing.step_time_s;
  const PushBounds b = push_bounds(c, feet(false), kMass, kOmega0, {0.0, -1.0});
  EXPECT_NEAR(b.r_max_m, 0.02, kTol);
  EXPECT_NEAR(b.gain_m[0], 0.3, kTol);  // max_step_length_m
  EXPECT_EQ(b.gain_m[1], 0.0);          // the left foot cannot cross the right
  EXPECT_NEAR(b.j1_Ns, control::j1_one_step_bound(kMass, kOmega0, 0.02, 0.3, T), 1e-9);
  EXPECT_DOUBLE_EQ(b.j2_Ns, b.j1_Ns);
  // Mirrored on the right foot, toward +y: the same.
  const PushBounds m = push_bounds(c, feet(false, model::Foot::kRight), kMass, kOmega0, {0.0, 1.0});
  EXPECT_NEAR(m.j1_Ns, b.j1_Ns, 1e-9);
  EXPECT_NEAR(m.j2_Ns, b.j2_Ns, 1e-9);
}

TEST(PushBounds, TowardTheStanceFootsSideNoStepGains) {
  const control::ControllerConfig c;
  const PushBounds b = push_bounds(c, feet(false), kMass, kOmega0, {0.0, 1.0});
  EXPECT_FALSE(b.steps);
  EXPECT_EQ(b.j1_Ns, b.j0_Ns);
  EXPECT_EQ(b.j2_Ns, b.j0_Ns);
}

TEST(PushBounds, ADiagonalStepLandsAtTheLegsReachOnTheLargestStep) {
  const control::ControllerConfig c;
  const PushBounds b = push_bounds(c, feet(false), kMass, kOmega0, {1.0, -1.0});
  // (0.2, -sqrt(0.3^2 - 0.2^2)) along (1, -1)/sqrt 2.
  EXPECT_NEAR(b.gain_m[0], (0.2 + std::sqrt(0.05)) / std::sqrt(2.0), 1e-9);
}

TEST(PushBounds, SidewaysFromTwoFeetJ1IsJ0) {
  const control::ControllerConfig c;
  for (const double dy : {-1.0, 1.0}) {
    const PushBounds b = push_bounds(c, feet(true), kMass, kOmega0, {0.0, dy});
    EXPECT_NEAR(b.r_max_m, 0.09, kTol) << dy;  // to the far foot's outer edge
    EXPECT_FALSE(b.steps) << dy;
    EXPECT_EQ(b.j1_Ns, b.j0_Ns) << dy;
    EXPECT_EQ(b.j2_Ns, b.j0_Ns) << dy;
  }
}

TEST(PushBounds, ForwardFromTwoFeetCountsTheWeightShift) {
  const control::ControllerConfig c;
  const double T = c.step.swing.step_time_s;
  const PushBounds b = push_bounds(c, feet(true), kMass, kOmega0, {1.0, 0.0});
  EXPECT_NEAR(b.r_max_m, 0.075, kTol);
  EXPECT_TRUE(b.steps);
  EXPECT_EQ(b.stance, model::Foot::kLeft);  // a tie: the left
  // The CoP on the right foot's outer edge (y -0.08) drives the ICP (y 0) to the left
  // rectangle's inner edge (y 0.05).
  const double shift = std::log(0.13 / 0.08) / kOmega0;
  EXPECT_NEAR(b.shift_s, shift, 1e-9);
  EXPECT_NEAR(b.time_s[0], T + shift + 0.05, 1e-9);
  EXPECT_NEAR(b.gain_m[0], 0.2, kTol);
  EXPECT_NEAR(b.gain_m[1], 0.2, kTol);
  EXPECT_NEAR(b.j1_Ns, bound(0.075, 0.2, T + shift + 0.05, 0.0, 0.0), 1e-9);
  EXPECT_LT(b.j0_Ns, b.j1_Ns);
  EXPECT_LT(b.j1_Ns, b.j2_Ns);
}

TEST(PushBounds, TheAdaptiveStepTimesBoundsAreAtItsShortest) {
  control::ControllerConfig c;
  c.step.adaptive_step_time = true;
  const PushBounds b = push_bounds(c, feet(false), kMass, kOmega0, {0.0, -1.0});
  EXPECT_DOUBLE_EQ(b.step_time_s, c.step.min_step_time_s);
  EXPECT_NEAR(b.j1_Ns,
              control::j1_one_step_bound(kMass, kOmega0, 0.02, 0.3, c.step.min_step_time_s), 1e-9);
}

}  // namespace
}  // namespace icub::hil
