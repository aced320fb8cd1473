// MuJoCo 2.2.2 as an oracle for our dynamics (CRBA, RNEA bias, ABA) and kinematics.
//
// The reduced URDF is given a dummy "world" link and a floating joint to root_link, which MuJoCo
// imports as a free joint; damping, friction loss and limits are removed and the compiler is
// told to keep inertias as written (see testing::mujoco_urdf). MuJoCo's free joint velocity is
// (world linear velocity of the body origin, BODY-axes angular velocity) and its quaternion is
// w-first. With v_mj = T v, T = diag(I, R_WB^T, P) (P: our joint order to MuJoCo's dof order),
// equal kinetic energy and power give
//   M = T^T M_mj T,   tau = T^T tau_mj,   b = T^T (b_mj + M_mj Tdot v),   vdot = T^T (qacc - Tdot
//   v).
// Tdot v = 0: only the angular block of T varies, and
//   d/dt(R^T) omega_W = -[omega_B]x R^T omega_W = -omega_B x omega_B = 0,
// so b = T^T b_mj and vdot = T^T qacc (checked numerically in VelocityMapHasNoRateTerm).
//
// Tolerances are absolute in SI units (the largest entries: M about 33 kg, b about 330 N);
// accelerations are compared relative to max(1, |vdot|_inf). Observed errors are near 1e-13,
// hence 1e-10 (tighter than needed to catch any modelling mistake).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "model/aba.hpp"
#include "model/crba.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"
#include "tests/tools/oracle_models.hpp"
#include "tests/tools/random_state.hpp"

namespace icub::model {
namespace {

using testing::MujocoData;
using testing::MujocoLayout;
using testing::MujocoModel;
using testing::RandomState;
using testing::VelocityMap;

constexpr int kSamples = 1000;
constexpr double kDynamicsTol = 1e-10;
constexpr double kKinematicsTol = 1e-10;
constexpr double kInertiaTol = 1e-12;

struct Worst {
  double error = 0.0;
  int sample = -1;
  void update(double e, int i) {
    if (e > error || sample < 0) {
      error = e;
      sample = i;
    }
  }
};

void report(const char* test, const char* quantity, const Worst& w, double tol) {
  std::printf("[ oracle   ] %s: max error of %s = %.3g (sample %d), tolerance %.0e\n", test,
              quantity, w.error, w.sample, tol);
}

// One MuJoCo model and data for the whole test program.
struct Oracle {
  MujocoModel m = testing::load_mujoco_model();
  MujocoData d{mj_makeData(m.get())};
  MujocoLayout layout = testing::mujoco_layout(m.get());
};
Oracle& oracle() {
  static Oracle o;
  return o;
}

// Entries of object `id` in an object-major MuJoCo array with n numbers per object.
const mjtNum* row(const mjtNum* array, int id, int n) {
  return array + static_cast<std::ptrdiff_t>(n) * id;
}

Vec3 vec3(const mjtNum* p) { return {p[0], p[1], p[2]}; }

Mat3 rotation_of(const mjtNum* xmat) {
  Mat3 R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = xmat[3 * r + c];
  }
  return R;
}

TEST(MujocoOracle, LoadErrorsNameTheFile) {
  const std::string missing = "/nonexistent/icub.urdf";
  try {
    testing::load_mujoco_model(missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing + ": cannot open"), std::string::npos) << e.what();
  }
}

TEST(MujocoOracle, ModelImportsExactly) {
  const Model& model = icub_model();
  const mjModel* m = oracle().m.get();
  EXPECT_EQ(m->nq, kNq);
  EXPECT_EQ(m->nv, kNv);
  EXPECT_EQ(m->njnt, kNumJoints + 1);
  EXPECT_EQ(m->nu, 0);
  EXPECT_EQ(m->ngeom, 0);
  EXPECT_EQ(m->nbody, 1 + kNumBodies + kNumFrames - 2) << "world, bodies, frame links (unfused)";

  // Nothing but rigid-body dynamics: no damping, friction loss, armature, springs or limits.
  for (int i = 0; i < m->nv; ++i) {
    EXPECT_EQ(m->dof_damping[i], 0.0) << "dof " << i;
    EXPECT_EQ(m->dof_frictionloss[i], 0.0) << "dof " << i;
    EXPECT_EQ(m->dof_armature[i], 0.0) << "dof " << i;
  }
  for (int j = 0; j < m->njnt; ++j) {
    EXPECT_EQ(m->jnt_limited[j], 0) << mj_id2name(m, mjOBJ_JOINT, j);
    EXPECT_EQ(m->jnt_stiffness[j], 0.0) << mj_id2name(m, mjOBJ_JOINT, j);
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m->opt.gravity[i], model.gravity_W[i]);

  // Masses and inertias as written (no balancing, bounds or inertia from geometry): MuJoCo
  // stores principal moments with the principal axes' orientation iquat, about ipos.
  EXPECT_NEAR(mj_getTotalmass(m), model.total_mass_kg, kInertiaTol);
  Worst inertia;
  for (int b = 0; b < kNumBodies; ++b) {
    const RawBody& raw = generated::kBodies[b];
    const int id = mj_name2id(m, mjOBJ_BODY, raw.name);
    ASSERT_GE(id, 0) << raw.name;
    EXPECT_NEAR(m->body_mass[id], raw.mass, kInertiaTol) << raw.name;
    const Vec3 ipos = vec3(row(m->body_ipos, id, 3));
    EXPECT_LT((ipos - Vec3(raw.p_BCom[0], raw.p_BCom[1], raw.p_BCom[2])).cwiseAbs().maxCoeff(),
              kInertiaTol)
        << raw.name;
    const mjtNum* iq = row(m->body_iquat, id, 4);
    const Mat3 R = Eigen::Quaterniond(iq[0], iq[1], iq[2], iq[3]).normalized().toRotationMatrix();
    const Vec3 principal = vec3(row(m->body_inertia, id, 3));
    const Mat3 I_mj = R * principal.asDiagonal() * R.transpose();
    const double* I = raw.I_Com;
    Mat3 I_ours;
    I_ours << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
    EXPECT_LT((I_mj - I_ours).cwiseAbs().maxCoeff(), kInertiaTol) << raw.name;
    inertia.update((I_mj - I_ours).cwiseAbs().maxCoeff(), b);
  }
  report("ModelImportsExactly", "body inertia about the CoM (kg m^2; sample = body)", inertia,
         kInertiaTol);
  for (int f = 0; f < kNumFrames; ++f) {
    const int id = mj_name2id(m, mjOBJ_BODY, std::string(kFrameNames[f]).c_str());
    EXPECT_GE(id, 0) << kFrameNames[f] << " should be a MuJoCo body";
  }
}

// Frame poses and velocities: checks the configuration and velocity maps.
TEST(MujocoOracle, FramePosesAndVelocitiesMatch) {
  const Model& model = icub_model();
  Data data;
  Oracle& o = oracle();
  RandomState rs(301);
  Worst pose, velocity;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    testing::to_mujoco_state(o.layout, q, v, o.d.get());
    mj_forward(o.m.get(), o.d.get());
    forward_kinematics(model, data, q, v);
    for (int f = 0; f < kNumFrames; ++f) {
      const int id = mj_name2id(o.m.get(), mjOBJ_BODY, std::string(kFrameNames[f]).c_str());
      ASSERT_GE(id, 0);
      const Se3& X = data.X_WF[f];
      const Vec3 p = vec3(row(o.d->xpos, id, 3));
      pose.update(std::max((X.R - rotation_of(row(o.d->xmat, id, 9))).cwiseAbs().maxCoeff(),
                           (X.p - p).cwiseAbs().maxCoeff()),
                  i);
      // mj_objectVelocity of the body frame (mjOBJ_XBODY; mjOBJ_BODY is the inertial frame):
      // (angular, linear) at the frame origin, world axes (flg_local = 0).
      mjtNum res[6];
      mj_objectVelocity(o.m.get(), o.d.get(), mjOBJ_XBODY, id, res, 0);
      Vec6 expected;
      expected << res[3], res[4], res[5], res[0], res[1], res[2];
      velocity.update(
          (frame_velocity(model, data, static_cast<Frame>(f)) - expected).cwiseAbs().maxCoeff(), i);
    }
  }
  EXPECT_LT(pose.error, kKinematicsTol) << "frame poses, sample " << pose.sample;
  EXPECT_LT(velocity.error, kKinematicsTol) << "frame velocities, sample " << velocity.sample;
  report("FramePosesAndVelocitiesMatch", "frame pose (R entries, m)", pose, kKinematicsTol);
  report("FramePosesAndVelocitiesMatch", "frame velocity (m/s, rad/s)", velocity, kKinematicsTol);
}

TEST(MujocoOracle, MassMatrixMatchesCrba) {
  const Model& model = icub_model();
  Data data;
  Oracle& o = oracle();
  RandomState rs(302);
  Worst err;
  double largest = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    testing::to_mujoco_state(o.layout, q, rs.velocity(2.0), o.d.get());
    mj_forward(o.m.get(), o.d.get());
    const VelocityMap T = testing::velocity_map(o.layout, q);
    const MassMatrix expected =
        T.transpose() * testing::mujoco_mass_matrix(o.m.get(), o.d.get()) * T;
    const MassMatrix& M = crba(model, data, q);
    err.update((M - expected).cwiseAbs().maxCoeff(), i);
    largest = std::max(largest, expected.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(err.error, kDynamicsTol) << "|M - T^T M_mj T|_max, sample " << err.sample;
  report("MassMatrixMatchesCrba", "M entries (kg, kg m, kg m^2)", err, kDynamicsTol);
  std::printf("[ oracle   ] MassMatrixMatchesCrba: largest |M| entry %.3g, relative error %.3g\n",
              largest, err.error / largest);
}

TEST(MujocoOracle, BiasForcesMatchNonlinearEffects) {
  const Model& model = icub_model();
  Data data;
  Oracle& o = oracle();
  RandomState rs(303);
  Worst err, passive;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    testing::to_mujoco_state(o.layout, q, v, o.d.get());
    mj_forward(o.m.get(), o.d.get());
    ASSERT_EQ(o.d->nefc, 0) << "no constraint may act";
    const VelocityMap T = testing::velocity_map(o.layout, q);
    const VelocityVector b_mj = Eigen::Map<const VelocityVector>(o.d->qfrc_bias);
    const VelocityVector expected = T.transpose() * b_mj;
    err.update((nonlinear_effects(model, data, q, v) - expected).cwiseAbs().maxCoeff(), i);
    passive.update(Eigen::Map<const VelocityVector>(o.d->qfrc_passive).cwiseAbs().maxCoeff(), i);
  }
  EXPECT_LT(err.error, kDynamicsTol) << "|C v + g - T^T b_mj|_max, sample " << err.sample;
  EXPECT_EQ(passive.error, 0.0) << "MuJoCo applied passive forces";
  report("BiasForcesMatchNonlinearEffects", "bias (N, N m)", err, kDynamicsTol);
}

// Tdot v = 0 along the motion itself, while Tdot w != 0 for another velocity w (so the check
// below can fail).
TEST(MujocoOracle, VelocityMapHasNoRateTerm) {
  const MujocoLayout& layout = oracle().layout;
  RandomState rs(304);
  constexpr double h = 1e-6;
  Worst along_v;
  double smallest_other = 1e300;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    const VelocityVector w = rs.velocity(2.0);
    const VelocityMap Tdot = (testing::velocity_map(layout, testing::integrate(q, v, h)) -
                              testing::velocity_map(layout, testing::integrate(q, v, -h))) /
                             (2.0 * h);
    along_v.update((Tdot * v).cwiseAbs().maxCoeff(), i);
    const Vec3 omega_v = v.segment<3>(3), omega_w = w.segment<3>(3);
    if (omega_v.cross(omega_w).norm() > 1.0) {
      smallest_other = std::min(smallest_other, (Tdot * w).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(along_v.error, 1e-8) << "|Tdot v|, sample " << along_v.sample;
  EXPECT_GT(smallest_other, 1e-3) << "|Tdot w| for w not parallel to v";
  report("VelocityMapHasNoRateTerm", "|Tdot v| (central difference)", along_v, 1e-8);
}

TEST(MujocoOracle, ForwardDynamicsMatchesAba) {
  const Model& model = icub_model();
  Data data;
  Oracle& o = oracle();
  RandomState rs(305);
  Worst err;
  double largest = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    const VelocityVector tau =
        rs.velocity(10.0);  // base wrench (world, about the root) and torques
    const VelocityMap T = testing::velocity_map(o.layout, q);
    testing::to_mujoco_state(o.layout, q, v, o.d.get());
    Eigen::Map<VelocityVector>(o.d->qfrc_applied) = T * tau;  // T^{-T} = T
    mj_forward(o.m.get(), o.d.get());
    ASSERT_EQ(o.d->nefc, 0);
    const VelocityVector expected = T.transpose() * Eigen::Map<const VelocityVector>(o.d->qacc);
    const VelocityVector& a = aba(model, data, q, v, tau);
    const double scale = std::max(1.0, expected.cwiseAbs().maxCoeff());
    err.update((a - expected).cwiseAbs().maxCoeff() / scale, i);
    largest = std::max(largest, expected.cwiseAbs().maxCoeff());
  }
  Eigen::Map<VelocityVector>(o.d->qfrc_applied).setZero();
  EXPECT_LT(err.error, kDynamicsTol) << "|aba - T^T qacc| / max(1, |qacc|), sample " << err.sample;
  report("ForwardDynamicsMatchesAba", "accelerations (relative)", err, kDynamicsTol);
  std::printf("[ oracle   ] ForwardDynamicsMatchesAba: largest |vdot| entry %.3g\n", largest);
}

}  // namespace
}  // namespace icub::model
