// The contact-wrench problem (paper eq. 5): its constraint rows mean what the contact model says,
// its momentum map is the rigid-body one, and its solutions have the expected structure.
#include "control/contact_wrench_problem.hpp"

#include <random>

#include <gtest/gtest.h>

namespace icub::control {
namespace {

constexpr double kMass = 33.06;
const model::Vec3 kGravity(0.0, 0.0, -9.81);

// The contact conditions written directly, without the matrix.
bool admissible(const ContactParameters& p, double f_min, double f_max, const Wrench& w) {
  const double fz = w(2);
  if (fz < f_min || fz > f_max) return false;
  if (std::abs(w(0)) > p.friction_coefficient * fz) return false;
  if (std::abs(w(1)) > p.friction_coefficient * fz) return false;
  const double cop_x = -w(4) / fz, cop_y = w(3) / fz;
  const model::FootRectangle& r = p.cop_rectangle;
  if (cop_x < r.x_min || cop_x > r.x_max || cop_y < r.y_min || cop_y > r.y_max) return false;
  return std::abs(w(5)) <= p.torsional_coefficient * fz;
}

TEST(ContactWrenchProblem, ConstraintRowsAreTheContactConditions) {
  const ContactParameters p;
  Eigen::Matrix<double, 12, 6> C;
  Eigen::Matrix<double, 12, 1> b;
  foot_wrench_constraints(p, model::Foot::kLeft, 10.0, 200.0, C, b);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inside = 0;
  for (int n = 0; n < 20000; ++n) {
    Wrench w;
    w << 40 * u(rng), 40 * u(rng), 110 + 110 * u(rng), 4 * u(rng), 10 * u(rng), 2 * u(rng);
    const bool rows = ((C * w - b).array() <= 0.0).all();
    EXPECT_EQ(rows, admissible(p, 10.0, 200.0, w)) << w.transpose();
    inside += rows ? 1 : 0;
  }
  EXPECT_GT(inside, 500) << "the sample exercises both sides";
}

TEST(ContactWrenchProblem, MomentumMapIsForceAtPointPlusMoment) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const model::Mat3 R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const model::Vec3 p_WC(u(rng), u(rng), u(rng)), p_WCom(u(rng), u(rng), u(rng));
    Wrench w;
    for (int k = 0; k < 6; ++k) w(k) = 50 * u(rng);
    const model::Vec6 h = foot_momentum_map(R, p_WC, p_WCom) * w;
    const model::Vec3 f_W = R * w.head<3>();
    EXPECT_LT((h.head<3>() - f_W).norm(), 1e-12);
    EXPECT_LT((h.tail<3>() - (R * w.tail<3>() + (p_WC - p_WCom).cross(f_W))).norm(), 1e-12);
  }
}

std::array<FootContact, 2> standing_feet() {
  std::array<FootContact, 2> feet;
  for (int i = 0; i < 2; ++i) {
    feet[i].active = true;
    feet[i].p_WC = model::Vec3(0.0, i == 0 ? 0.07 : -0.07, 0.0);
  }
  return feet;
}

TEST(ContactWrenchProblem, OneFootReachesAnAdmissibleTarget) {
  ContactWrenchProblem problem{ContactParameters{}};
  auto feet = standing_feet();
  feet[1].active = false;
  const model::Vec3 p_WCom(0.02, 0.07, 0.53);
  // CoM accelerating 0.2 m/s^2 sideways: needs the CoP 0.53 * 0.2 / 9.81 = 11 mm off, inside.
  model::Vec6 hdot = model::Vec6::Zero();
  hdot(1) = kMass * 0.2;
  const ContactWrenchSolution& s = problem.solve(feet, hdot, kMass, kGravity, p_WCom);
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_LT((s.hdot_W - hdot).norm(), 0.05) << "only the regulariser's bias remains";
  EXPECT_TRUE(s.w_C[1].isZero());
  EXPECT_NEAR(s.w_C[0](2), kMass * 9.81, 0.05);
}

TEST(ContactWrenchProblem, CopSaturatesAtTheControlRectangle) {
  ContactWrenchProblem problem{ContactParameters{}};
  auto feet = standing_feet();
  feet[1].active = false;
  const model::Vec3 p_WCom(0.02, 0.07, 0.53);
  model::Vec6 hdot = model::Vec6::Zero();
  hdot(1) = kMass * 1.0;  // would need the CoP 54 mm to the right: beyond y_min = -20 mm
  const ContactWrenchSolution& s = problem.solve(feet, hdot, kMass, kGravity, p_WCom);
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_NEAR(s.cop_C[0].y(), problem.parameters().cop_rectangle.y_min, 1e-9);
  EXPECT_GT((s.hdot_W - hdot).norm(), 1.0) << "the target is out of reach";
}

TEST(ContactWrenchProblem, SymmetricStanceSharesTheWeightEqually) {
  ContactWrenchProblem problem{ContactParameters{}};
  const auto feet = standing_feet();
  const ContactWrenchSolution& s =
      problem.solve(feet, model::Vec6::Zero(), kMass, kGravity, model::Vec3(0.0, 0.0, 0.53));
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_NEAR(s.w_C[0](2), s.w_C[1](2), 1e-6);
  EXPECT_NEAR(s.w_C[0](2) + s.w_C[1](2), kMass * 9.81, 0.05);
  EXPECT_LT(s.hdot_W.norm(), 0.05);
}

TEST(ContactWrenchProblem, NormalForceBoundsHoldAndContradictoryOnesAreInfeasible) {
  ContactWrenchProblem problem{ContactParameters{}};
  auto feet = standing_feet();
  feet[1].f_min_N = 0.0;
  feet[1].f_max_N = 5.0;  // unloading the right foot
  const ContactWrenchSolution& s =
      problem.solve(feet, model::Vec6::Zero(), kMass, kGravity, model::Vec3(0.0, 0.0, 0.53));
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_LE(s.w_C[1](2), 5.0 + 1e-9);
  EXPECT_GE(s.w_C[1](2), -1e-9);
  feet[1].f_min_N = 10.0;  // f_min above f_max
  EXPECT_EQ(
      problem.solve(feet, model::Vec6::Zero(), kMass, kGravity, model::Vec3(0, 0, 0.53)).status,
      QpStatus::kInfeasible);
  feet[0].active = feet[1].active = false;
  EXPECT_EQ(
      problem.solve(feet, model::Vec6::Zero(), kMass, kGravity, model::Vec3(0, 0, 0.53)).status,
      QpStatus::kInvalidInput);
}

}  // namespace
}  // namespace icub::control
