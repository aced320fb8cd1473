// The torque problem (paper eq. 6) against the forward dynamics it promises: applying its torques
// and the given sole wrenches, ABA (independent of the projection) must give sole accelerations
// equal to a_des, and the torques must be the closest to tau_0 among all that do.
#include "control/whole_body_torques.hpp"

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "model/aba.hpp"
#include "model/crba.hpp"
#include "model/foot_geometry.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "model/rnea.hpp"
#include "tests/tools/alloc_counter.hpp"
#include "tests/tools/random_state.hpp"

namespace icub::control {
namespace {

struct Problem {
  model::ConfigVector q;
  model::VelocityVector v;
  SoleJacobians J;
  SoleVector Jdot_v, f_W, a_des;
  model::JointVector tau0;
};

// Random standing-like states: home posture plus noise, random velocities and wrenches.
Problem random_problem(testing::RandomState& rs, model::Data& d) {
  const model::Model& m = model::icub_model();
  Problem p;
  p.q = model::neutral_configuration();
  p.q.segment<4>(3) =
      Eigen::Quaterniond(Eigen::AngleAxisd(rs.uniform(-0.3, 0.3), model::Vec3::UnitX())).coeffs();
  p.q.tail<model::kNumJoints>() = model::home_posture_rad();
  for (int j = 0; j < model::kNumJoints; ++j) p.q[7 + j] += rs.uniform(-0.2, 0.2);
  p.v = rs.velocity(0.5);
  model::forward_kinematics(m, d, p.q, p.v);
  model::FrameJacobian Jf;
  for (int i = 0; i < 2; ++i) {
    const model::Frame f = model::sole_frame(static_cast<model::Foot>(i));
    model::frame_jacobian(m, d, f, Jf);
    p.J.middleRows<6>(6 * i) = Jf;
    p.Jdot_v.segment<6>(6 * i) = model::frame_jdot_v(m, d, f);
  }
  for (int k = 0; k < 12; ++k) {
    p.f_W[k] = rs.uniform(-20.0, 20.0) + ((k % 6) == 2 ? 160.0 : 0.0);
    p.a_des[k] = rs.uniform(-1.0, 1.0);
  }
  for (int j = 0; j < model::kNumJoints; ++j) p.tau0[j] = rs.uniform(-10.0, 10.0);
  return p;
}

// Generalised forces of the sole wrenches (world axes, about each sole origin) as body forces
// for ABA (world axes, about the world origin).
model::BodyForces body_forces(const model::Data& d, const SoleVector& f_W) {
  const model::Model& m = model::icub_model();
  model::BodyForces f{};
  for (int i = 0; i < 2; ++i) {
    const model::Frame frame = model::sole_frame(static_cast<model::Foot>(i));
    const model::Vec3 p = model::frame_pose(d, frame).p;
    const model::Vec3 force = f_W.segment<3>(6 * i);
    f[m.frame_body[model::index(frame)]].f += force;
    f[m.frame_body[model::index(frame)]].n += f_W.segment<3>(6 * i + 3) + p.cross(force);
  }
  return f;
}

TEST(WholeBodyTorques, AbaWithTheTorquesGivesTheDesiredSoleAccelerations) {
  const model::Model& m = model::icub_model();
  model::Data d;
  testing::RandomState rs(7);
  WholeBodyTorques solver;
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const Problem p = random_problem(rs, d);
    const model::MassMatrix M = model::crba(m, d, p.q);
    const model::VelocityVector h = model::nonlinear_effects(m, d, p.q, p.v);
    model::JointVector tau;
    ASSERT_TRUE(solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau));

    model::forward_kinematics(m, d, p.q, p.v);
    const model::BodyForces f_ext = body_forces(d, p.f_W);
    model::VelocityVector tau_full = model::VelocityVector::Zero();
    tau_full.tail<model::kNumJoints>() = tau;
    const model::VelocityVector vdot = model::aba(m, d, p.q, p.v, tau_full, f_ext);
    const SoleVector a = p.J * vdot + p.Jdot_v;
    worst = std::max(worst, (a - p.a_des).cwiseAbs().maxCoeff());
    EXPECT_LT((a - p.a_des).cwiseAbs().maxCoeff(), 1e-6) << "sample " << n;
  }
  std::printf("max sole acceleration error %.3g m/s^2 (rad/s^2)\n", worst);
}

// A sole direction handed to a joint (the knee guard): the joint gets its acceleration, the sole
// its other five; at a partial weight the blended row holds; at weight 0 nothing changes.
TEST(WholeBodyTorques, ASoleDirectionHandedToAJointGivesTheJointItsAcceleration) {
  const model::Model& m = model::icub_model();
  model::Data d;
  testing::RandomState rs(11);
  WholeBodyTorques solver;
  const int knee = model::joint_index("r_knee");
  for (int n = 0; n < 50; ++n) {
    const Problem p = random_problem(rs, d);
    const model::MassMatrix M = model::crba(m, d, p.q);
    const model::VelocityVector h = model::nonlinear_effects(m, d, p.q, p.v);
    SoleRowToJoint to;
    to.sole = 1;
    to.direction_W = model::Vec3(rs.uniform(-1, 1), rs.uniform(-1, 1), 1.0).normalized();
    to.joint = knee;
    to.joint_acceleration_radps2 = rs.uniform(-20.0, 20.0);
    to.sense = -1.0;
    to.weight = n % 2 == 0 ? 1.0 : 0.5;
    model::JointVector tau;
    ASSERT_TRUE(solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau, &to));
    model::forward_kinematics(m, d, p.q, p.v);
    model::VelocityVector tau_full = model::VelocityVector::Zero();
    tau_full.tail<model::kNumJoints>() = tau;
    const model::VelocityVector vdot = model::aba(m, d, p.q, p.v, tau_full, body_forces(d, p.f_W));
    const SoleVector a = p.J * vdot + p.Jdot_v;
    const model::Vec3& u = to.direction_W;
    const model::Mat3 P = model::Mat3::Identity() - u * u.transpose();
    EXPECT_LT((a.head<6>() - p.a_des.head<6>()).cwiseAbs().maxCoeff(), 1e-6) << "the other sole";
    EXPECT_LT((P * (a.segment<3>(6) - p.a_des.segment<3>(6))).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((a.tail<3>() - p.a_des.tail<3>()).cwiseAbs().maxCoeff(), 1e-6);
    // The blended row, (1 - w) sole error / n_sole - w joint error / n_joint = 0 (sense -1): the
    // sole's error along u and the joint's have the same sign.
    const double sole_error = u.dot(a.segment<3>(6) - p.a_des.segment<3>(6));
    const double joint_error = vdot[6 + knee] - to.joint_acceleration_radps2;
    if (to.weight < 1.0) {
      EXPECT_GE(sole_error * joint_error, -1e-9) << "sample " << n;
    }
    if (to.weight == 1.0) {
      EXPECT_NEAR(vdot[6 + knee], to.joint_acceleration_radps2, 1e-4);
    }
    // Weight 0: the plain problem, bit for bit.
    to.weight = 0.0;
    model::JointVector tau_off, tau_plain;
    ASSERT_TRUE(solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau_off, &to));
    ASSERT_TRUE(solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau_plain));
    EXPECT_TRUE((tau_off.array() == tau_plain.array()).all());
  }
}

TEST(WholeBodyTorques, TorquesAreTheClosestToThePosturalOnes) {
  // tau - tau_0 lies in the row space of Lambda: orthogonal to its null space.
  const model::Model& m = model::icub_model();
  model::Data d;
  testing::RandomState rs(8);
  WholeBodyTorques solver(model::JointVector::Ones(), 0.0);
  for (int n = 0; n < 100; ++n) {
    const Problem p = random_problem(rs, d);
    const model::MassMatrix M = model::crba(m, d, p.q);
    const model::VelocityVector h = model::nonlinear_effects(m, d, p.q, p.v);
    model::JointVector tau;
    ASSERT_TRUE(solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau));
    const auto& L = solver.lambda();
    Eigen::JacobiSVD<Eigen::Matrix<double, 12, model::kNumJoints>> svd(L, Eigen::ComputeFullV);
    const auto null_basis = svd.matrixV().rightCols<model::kNumJoints - 12>();
    const double scale = 1.0 + (tau - p.tau0).norm();
    EXPECT_LT((null_basis.transpose() * (tau - p.tau0)).norm() / scale, 1e-9) << "sample " << n;
    // A torque in the null space does not change the sole accelerations.
    EXPECT_LT((L * null_basis.col(0)).norm(), 1e-9);
  }
}

TEST(WholeBodyTorques, RejectsNonFiniteInput) {
  const model::Model& m = model::icub_model();
  model::Data d;
  testing::RandomState rs(9);
  Problem p = random_problem(rs, d);
  const model::MassMatrix M = model::crba(m, d, p.q);
  const model::VelocityVector h = model::nonlinear_effects(m, d, p.q, p.v);
  model::JointVector tau = model::JointVector::Constant(3.0);
  p.f_W[2] = std::numeric_limits<double>::quiet_NaN();
  WholeBodyTorques solver;
  EXPECT_FALSE(solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau));
  EXPECT_TRUE((tau.array() == 3.0).all()) << "tau is left unchanged on failure";
  model::MassMatrix bad = M;
  bad(0, 0) = -1.0;
  p.f_W[2] = 0.0;
  EXPECT_FALSE(solver.compute(bad, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau));
}

TEST(WholeBodyTorques, DoesNotAllocate) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  const model::Model& m = model::icub_model();
  model::Data d;
  testing::RandomState rs(10);
  const Problem p = random_problem(rs, d);
  const model::MassMatrix M = model::crba(m, d, p.q);
  const model::VelocityVector h = model::nonlinear_effects(m, d, p.q, p.v);
  WholeBodyTorques solver;
  model::JointVector tau;
  SoleRowToJoint to;
  to.sole = 0;
  to.joint = model::joint_index("l_knee");
  to.weight = 0.5;
  testing::AllocationGuard guard;
  int solved = 0;
  for (int n = 0; n < 1000; ++n)
    solved +=
        solver.compute(M, h, p.J, p.Jdot_v, p.f_W, p.a_des, p.tau0, tau, n % 2 ? &to : nullptr);
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_EQ(solved, 1000);
}

}  // namespace
}  // namespace icub::control
