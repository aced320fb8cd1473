// Identities the rigid-body algorithms must satisfy among themselves and against finite
// differences of forward kinematics (which share no code with the dynamics).
#include <functional>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "model/aba.hpp"
#include "model/centroidal.hpp"
#include "model/crba.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"
#include "tests/tools/random_state.hpp"

namespace icub::model {
namespace {

using testing::integrate;
using testing::RandomState;

constexpr int kSamples = 200;
constexpr double kFdStep = 1e-6;

// Central difference of a vector function of q along v: d/dt f(q(t)) with qdot = v.
template <typename F>
auto along(const ConfigVector& q, const VelocityVector& v, F&& f) {
  return ((f(integrate(q, v, kFdStep)) - f(integrate(q, v, -kFdStep))) / (2.0 * kFdStep)).eval();
}

// Angular velocity (world) from a rotation's central difference.
Vec3 angular_rate(const Mat3& R_plus, const Mat3& R_minus) {
  const Mat3 dR = R_plus * R_minus.transpose();  // exp(2 h [w])
  const Eigen::AngleAxisd aa(dR);
  return aa.axis() * aa.angle() / (2.0 * kFdStep);
}

TEST(DynamicsConsistency, RneaIsMassMatrixTimesAccelerationPlusBias) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(1);
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    const VelocityVector a = rs.velocity(5.0);
    const VelocityVector tau = rnea(m, d, q, v, a);
    const VelocityVector h = nonlinear_effects(m, d, q, v);
    const MassMatrix M = crba(m, d, q);
    EXPECT_LT((M * a + h - tau).cwiseAbs().maxCoeff(), 1e-10) << "sample " << i;
  }
}

TEST(DynamicsConsistency, MassMatrixIsSymmetricPositiveDefinite) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(2);
  for (int i = 0; i < kSamples; ++i) {
    const MassMatrix& M = crba(m, d, rs.configuration());
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    Eigen::SelfAdjointEigenSolver<MassMatrix> eig(M, Eigen::EigenvaluesOnly);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-8) << "sample " << i;
    // The root block is the whole body's spatial inertia: mass on the diagonal.
    EXPECT_NEAR(M(0, 0), m.total_mass_kg, 1e-12);
    EXPECT_NEAR(M(1, 1), m.total_mass_kg, 1e-12);
    EXPECT_NEAR(M(2, 2), m.total_mass_kg, 1e-12);
  }
}

TEST(DynamicsConsistency, AbaInvertsRnea) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(3);
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    const VelocityVector a = rs.velocity(5.0);
    const VelocityVector tau = rnea(m, d, q, v, a);
    const VelocityVector a2 = aba(m, d, q, v, tau);
    EXPECT_LT((a2 - a).cwiseAbs().maxCoeff(), 1e-8) << "sample " << i;
  }
}

TEST(DynamicsConsistency, ExternalForcesActLikeJacobianTransposeTorques) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(31);
  FrameJacobian J;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    const VelocityVector tau = rs.velocity(5.0);
    // A force and a moment at a random frame of interest, in world axes.
    const Frame frame = static_cast<Frame>(i % kNumFrames);
    const Vec3 f_W(rs.uniform(-50, 50), rs.uniform(-50, 50), rs.uniform(-50, 50));
    const Vec3 n_W(rs.uniform(-5, 5), rs.uniform(-5, 5), rs.uniform(-5, 5));
    forward_kinematics(m, d, q);
    frame_jacobian(m, d, frame, J);
    const Vec3 p_W = frame_pose(d, frame).p;
    Vec6 wrench;
    wrench << f_W, n_W;
    const VelocityVector expected = aba(m, d, q, v, tau + J.transpose() * wrench);
    BodyForces f_ext{};
    f_ext[m.frame_body[index(frame)]] = {f_W, n_W + p_W.cross(f_W)};
    const VelocityVector got = aba(m, d, q, v, tau, f_ext);
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + expected.cwiseAbs().maxCoeff()))
        << "sample " << i;
  }
}

TEST(DynamicsConsistency, GravityIsHeldByTheRootAtRest) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(4);
  const ConfigVector q = rs.configuration();
  const VelocityVector g = nonlinear_effects(m, d, q, VelocityVector::Zero());
  EXPECT_NEAR(g[0], 0.0, 1e-10);
  EXPECT_NEAR(g[1], 0.0, 1e-10);
  EXPECT_NEAR(g[2], m.total_mass_kg * 9.81, 1e-9);
  // Free fall: no torques, no root wrench, everything accelerates with g.
  const VelocityVector a = aba(m, d, q, VelocityVector::Zero(), VelocityVector::Zero());
  EXPECT_LT((a.head<3>() - m.gravity_W).norm(), 1e-9);
  EXPECT_LT(a.tail<kNv - 3>().cwiseAbs().maxCoeff(), 1e-9);
}

TEST(DynamicsConsistency, FrameJacobiansMatchFiniteDifferences) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(5);
  FrameJacobian J;
  for (int i = 0; i < 50; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(1.0);
    forward_kinematics(m, d, q);
    for (int k = 0; k < kNumFrames; ++k) {
      const Frame frame = static_cast<Frame>(k);
      frame_jacobian(m, d, frame, J);
      const Vec6 Jv = J * v;
      Data dp, dm;
      forward_kinematics(m, dp, integrate(q, v, kFdStep));
      forward_kinematics(m, dm, integrate(q, v, -kFdStep));
      const Vec3 lin = (dp.X_WF[k].p - dm.X_WF[k].p) / (2.0 * kFdStep);
      const Vec3 ang = angular_rate(dp.X_WF[k].R, dm.X_WF[k].R);
      EXPECT_LT((Jv.head<3>() - lin).norm(), 1e-7) << kFrameNames[k] << " sample " << i;
      EXPECT_LT((Jv.tail<3>() - ang).norm(), 1e-7) << kFrameNames[k] << " sample " << i;
      forward_kinematics(m, d, q, v);
      EXPECT_LT((frame_velocity(m, d, frame) - Jv).norm(), 1e-12);
    }
  }
}

TEST(DynamicsConsistency, JdotVMatchesFiniteDifferencesOfTheJacobian) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(6);
  for (int i = 0; i < 50; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    forward_kinematics(m, d, q, v);
    for (int k = 0; k < kNumFrames; ++k) {
      const Frame frame = static_cast<Frame>(k);
      const Vec6 jdot_v = frame_jdot_v(m, d, frame);
      const Vec6 fd = along(q, v, [&](const ConfigVector& qq) {
        Data dd;
        FrameJacobian J;
        forward_kinematics(m, dd, qq);
        frame_jacobian(m, dd, frame, J);
        return (J * v).eval();
      });
      EXPECT_LT((jdot_v - fd).norm(), 1e-6 * (1.0 + fd.norm()))
          << kFrameNames[k] << " sample " << i;
    }
  }
}

TEST(DynamicsConsistency, CentroidalMomentumIsTheSumOfLinkMomenta) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(7);
  for (int i = 0; i < 50; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    forward_kinematics(m, d, q);
    centroidal_map(m, d);
    const Vec6 h = d.A_G * v;
    const Vec3 p_G = d.p_WCom;

    // Each body's momentum from finite differences of its placement.
    Data dp, dm;
    forward_kinematics(m, dp, integrate(q, v, kFdStep));
    forward_kinematics(m, dm, integrate(q, v, -kFdStep));
    Vec3 l = Vec3::Zero(), k = Vec3::Zero();
    for (int b = 0; b < kNumBodies; ++b) {
      const Inertia& I = m.inertia[b];
      if (I.m == 0.0) continue;
      const Vec3 c_local = I.com();
      const Vec3 c = d.X_WB[b].act(c_local);
      const Vec3 c_dot = (dp.X_WB[b].act(c_local) - dm.X_WB[b].act(c_local)) / (2.0 * kFdStep);
      const Vec3 w = angular_rate(dp.X_WB[b].R, dm.X_WB[b].R);
      const Mat3 I_com = I.I + I.m * skew(c_local) * skew(c_local);
      const Mat3& R = d.X_WB[b].R;
      l += I.m * c_dot;
      k += R * I_com * R.transpose() * w + (c - p_G).cross(I.m * c_dot);
    }
    EXPECT_LT((h.head<3>() - l).norm(), 1e-6 * (1.0 + l.norm())) << "sample " << i;
    EXPECT_LT((h.tail<3>() - k).norm(), 1e-6 * (1.0 + k.norm())) << "sample " << i;

    // centroidal_bias computes the same momentum by a different pass.
    forward_kinematics(m, d, q, v);
    centroidal_bias(m, d);
    EXPECT_LT((d.h_G - h).norm(), 1e-10 * (1.0 + h.norm()));
    // CoM Jacobian = linear rows / m, and matches the CoM's finite difference.
    center_of_mass(m, dp);
    center_of_mass(m, dm);
    const Vec3 com_dot = (dp.p_WCom - dm.p_WCom) / (2.0 * kFdStep);
    EXPECT_LT((d.J_WCom * v - com_dot).norm(), 1e-7);
    EXPECT_LT((d.v_WCom - com_dot).norm(), 1e-7);
  }
}

TEST(DynamicsConsistency, CentroidalBiasMatchesFiniteDifferencesOfTheMomentum) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(8);
  for (int i = 0; i < 50; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    forward_kinematics(m, d, q, v);
    centroidal_bias(m, d);
    const Vec6 fd = along(q, v, [&](const ConfigVector& qq) {
      Data dd;
      forward_kinematics(m, dd, qq);
      centroidal_map(m, dd);
      return (dd.A_G * v).eval();
    });
    EXPECT_LT((d.Adot_G_v - fd).norm(), 1e-6 * (1.0 + fd.norm())) << "sample " << i;
  }
}

TEST(DynamicsConsistency, MomentumRateEqualsGravityInFreeFall) {
  // With no joint torques and no contact, the centroidal momentum rate is m g (no moment).
  const Model& m = icub_model();
  Data d;
  RandomState rs(9);
  for (int i = 0; i < 50; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    const VelocityVector a = aba(m, d, q, v, VelocityVector::Zero());
    forward_kinematics(m, d, q, v);
    centroidal_map(m, d);
    centroidal_bias(m, d);
    const Vec6 hdot = d.A_G * a + d.Adot_G_v;
    EXPECT_LT((hdot.head<3>() - m.total_mass_kg * m.gravity_W).norm(), 1e-8) << "sample " << i;
    EXPECT_LT(hdot.tail<3>().norm(), 1e-8) << "sample " << i;
  }
}

}  // namespace
}  // namespace icub::model
