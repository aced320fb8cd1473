// The simulator beside MuJoCo 2.2.2 (Debian libmujoco-dev) on the same reduced iCub model, without
// contact: forward dynamics per state, and trajectories under the same torque
// profile with matched integrators.
//
// MuJoCo's model comes from tests/tools/oracle_models (free joint to root_link, no damping,
// friction loss, limits or geometry; conventions in oracle_models.hpp: v_mj = T v, vdot = T^T
// qacc, qfrc_applied = T tau). The simulator is set up to the same physics: no contact, no joint
// damping, Coulomb friction or stops (JointParams), actuators without lag (time constant 0, so the
// applied torque is the command), gravity on in both (-9.81 z).
//
// Integrators. MuJoCo 2.2.2's mj_step with mjINT_EULER (the default) runs mj_forward and then
// mj_Euler, which, with no dof damping, is mj_advance: qvel += h qacc, then mj_integratePos with
// the *new* qvel; the free joint's quaternion advances by mju_quatIntegrate, a right
// multiplication by exp(h omega_B / 2) with the body-axes angular velocity. Ours
// (sim/simulator.cpp) is the same semi-implicit Euler: v += h vdot, then q from the new v, the
// quaternion left- multiplied by exp(h omega_W / 2) with omega_W = R omega_B: the same rotation. So
// with opt.timestep = our physics step and the same torques held over each controller period, both
// make the same sequence of states up to rounding.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "sim/simulator.hpp"
#include "tests/tools/oracle_models.hpp"
#include "tests/tools/random_state.hpp"

namespace icub::sim {
namespace {

using model::ConfigVector;
using model::JointVector;
using model::Vec3;
using model::VelocityVector;
using testing::VelocityMap;

// One MuJoCo model and data for the test program.
struct Oracle {
  testing::MujocoModel m = testing::load_mujoco_model();
  testing::MujocoData d{mj_makeData(m.get())};
  testing::MujocoLayout layout = testing::mujoco_layout(m.get());
};
Oracle& oracle() {
  static Oracle o;
  return o;
}

// The simulator with MuJoCo's physics: no contact, damping, Coulomb friction, stops or lag.
SimConfig oracle_config(double period_s, int substeps) {
  SimConfig c;
  c.period_s = period_s;
  c.substeps = substeps;
  c.contact_enabled = false;
  c.gravity = true;
  c.joints.damping_from_urdf = false;
  c.joints.damping_Nmsprad = 0.0;
  c.joints.coulomb_Nm = 0.0;
  c.joints.stop_stiffness_Nmprad = 0.0;
  c.joints.stop_damping_Nmsprad = 0.0;
  c.joints.actuator_time_constant_s = 0.0;
  return c;
}

// qfrc_applied for joint torques (zero root wrench).
void apply_joint_torques(const testing::MujocoLayout& layout, const JointVector& tau, mjData* d) {
  for (int i = 0; i < model::kNv; ++i) d->qfrc_applied[i] = 0.0;
  for (int j = 0; j < model::kNumJoints; ++j) d->qfrc_applied[layout.dof[j]] = tau[j];
}

// Our configuration from MuJoCo's qpos.
ConfigVector from_mujoco(const testing::MujocoLayout& layout, const mjData* d) {
  ConfigVector q;
  const mjtNum* p = d->qpos + layout.free_qpos;
  q.head<3>() << p[0], p[1], p[2];
  q.segment<4>(3) << p[4], p[5], p[6], p[3];  // x y z w <- w x y z
  for (int j = 0; j < model::kNumJoints; ++j) q[7 + j] = d->qpos[layout.qpos[j]];
  return q;
}

// Per state: the simulator's vdot (one physics step from reset(q, v) with the torque command)
// against MuJoCo's qacc from mj_forward, on random states within the joint limits (so stops would
// be inactive even if they were on) and random torques within the torque limits. Errors are
// reported absolute (m/s^2, rad/s^2) and relative to max(1, |vdot|_inf), as the model's oracle
// test does; the tolerance 1e-8 applies to both.
TEST(SimMujoco, ForwardDynamicsAgreesPerState) {
  Oracle& o = oracle();
  auto sim = std::make_unique<Simulator>(model::icub_model(), oracle_config(0.25e-3, 1));
  testing::RandomState rs(501);
  constexpr int kSamples = 1000;
  double worst_abs = 0.0, worst_rel = 0.0, largest = 0.0, largest_friction = 0.0;
  int worst_sample = -1;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    const VelocityVector v = rs.velocity(2.0);
    JointVector tau;
    for (int j = 0; j < model::kNumJoints; ++j) {
      const double lim = sim->model().torque_limit_Nm[j];
      tau[j] = rs.uniform(-lim, lim);
    }
    sim->reset(q, v);
    sim->set_torque_command(tau);
    sim->step();
    const VelocityVector& ours = sim->state().vdot;
    largest_friction =
        std::max(largest_friction, sim->state().tau_friction_Nm.cwiseAbs().maxCoeff());

    testing::to_mujoco_state(o.layout, q, v, o.d.get());
    apply_joint_torques(o.layout, tau, o.d.get());
    mj_forward(o.m.get(), o.d.get());
    ASSERT_EQ(o.d->nefc, 0) << "no constraint may act";
    const VelocityMap T = testing::velocity_map(o.layout, q);
    const VelocityVector expected = T.transpose() * Eigen::Map<const VelocityVector>(o.d->qacc);

    const double abs_err = (ours - expected).cwiseAbs().maxCoeff();
    const double scale = std::max(1.0, expected.cwiseAbs().maxCoeff());
    if (abs_err > worst_abs) {
      worst_abs = abs_err;
      worst_sample = i;
    }
    worst_rel = std::max(worst_rel, abs_err / scale);
    largest = std::max(largest, expected.cwiseAbs().maxCoeff());
  }
  std::printf(
      "[ mujoco   ] per state (%d random states): max |vdot - T^T qacc| = %.3g absolute "
      "(sample %d), %.3g relative to max(1, |vdot|); largest |vdot| entry %.3g\n",
      kSamples, worst_abs, worst_sample, worst_rel, largest);
  EXPECT_EQ(largest_friction, 0.0) << "damping, friction or a stop acted";
  EXPECT_LT(worst_abs, 1e-8);
  EXPECT_LT(worst_rel, 1e-8);
}

// Trajectories: the same initial state (home posture, velocities up to 0.1 rad/s or m/s) and
// torque profile (a sinusoid per joint, up to 0.3% of its torque limit: floating free, without
// damping, the legs are light, 0.1 N m turns an ankle at 10 rad/s^2; held over each 1 ms
// controller period) for 1 s, ours at the shipped 4 sub-steps,
// MuJoCo at opt.timestep = 0.25 ms with mjINT_EULER, 4 mj_step per period. Compared at every
// period: joint positions (rad; bound 1e-3), base position (m) and base orientation
// (angle of R_ours^T R_mj, rad), both also held to 1e-3. Gravity on: the robot falls freely, which
// changes nothing in the joint dynamics but exercises the base integration.
TEST(SimMujoco, TrajectoriesAgreeWithMatchedIntegrators) {
  Oracle& o = oracle();
  const SimConfig cfg = oracle_config(1.0e-3, SimConfig{}.substeps);
  const double h = cfg.period_s / cfg.substeps;
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);

  ConfigVector q0 = model::neutral_configuration();
  q0.head<3>() << 0.0, 0.0, 1.0;
  const Eigen::Quaterniond quat0(Eigen::AngleAxisd(0.3, Vec3(0.2, 1.0, 0.1).normalized()));
  q0.segment<4>(3) << quat0.x(), quat0.y(), quat0.z(), quat0.w();
  q0.tail<model::kNumJoints>() = model::home_posture_rad();
  VelocityVector v0;
  std::mt19937_64 rng(502);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < model::kNv; ++i) v0[i] = 0.2 * (u(rng) - 0.5);
  JointVector amplitude, omega, phase;
  for (int j = 0; j < model::kNumJoints; ++j) {
    amplitude[j] = 0.003 * sim->model().torque_limit_Nm[j] * (0.5 + 0.5 * u(rng));
    omega[j] = 2.0 * std::numbers::pi * (0.5 + 2.5 * u(rng));
    phase[j] = 2.0 * std::numbers::pi * u(rng);
  }

  sim->reset(q0, v0);
  mj_resetData(o.m.get(), o.d.get());
  o.m->opt.timestep = h;
  o.m->opt.integrator = mjINT_EULER;
  testing::to_mujoco_state(o.layout, q0, v0, o.d.get());

  double joint_err = 0.0, base_pos_err = 0.0, base_rot_err = 0.0, joint_travel = 0.0;
  const int periods = static_cast<int>(std::lround(1.0 / cfg.period_s));
  for (int k = 0; k < periods; ++k) {
    const double t = k * cfg.period_s;
    const JointVector tau =
        (amplitude.array() * (omega.array() * t + phase.array()).sin()).matrix();
    sim->set_torque_command(tau);
    sim->step();
    apply_joint_torques(o.layout, tau, o.d.get());
    for (int s = 0; s < cfg.substeps; ++s) mj_step(o.m.get(), o.d.get());

    const ConfigVector& q = sim->state().q;
    const ConfigVector q_mj = from_mujoco(o.layout, o.d.get());
    joint_err = std::max(
        joint_err,
        (q.tail<model::kNumJoints>() - q_mj.tail<model::kNumJoints>()).cwiseAbs().maxCoeff());
    base_pos_err = std::max(base_pos_err, (q.head<3>() - q_mj.head<3>()).norm());
    const Eigen::Quaterniond a(q[6], q[3], q[4], q[5]), b(q_mj[6], q_mj[3], q_mj[4], q_mj[5]);
    base_rot_err = std::max(base_rot_err, a.angularDistance(b));
    joint_travel = std::max(
        joint_travel,
        (q.tail<model::kNumJoints>() - q0.tail<model::kNumJoints>()).cwiseAbs().maxCoeff());
  }
  std::printf(
      "[ mujoco   ] 1 s trajectory, h = %g s (%d sub-steps per %g s period): max joint "
      "error %.3g rad, base position %.3g m, base orientation %.3g rad; largest joint travel "
      "%.3g rad, base fell %.3f m, MuJoCo time %.6f s\n",
      h, cfg.substeps, cfg.period_s, joint_err, base_pos_err, base_rot_err, joint_travel,
      q0.z() - sim->state().q.z(), o.d->time);
  EXPECT_NEAR(o.d->time, sim->state().time_s, 1e-12);
  EXPECT_GT(joint_travel, 0.05) << "the joints should move";
  EXPECT_LT(joint_err, 1e-3);
  EXPECT_LT(base_pos_err, 1e-3);
  EXPECT_LT(base_rot_err, 1e-3);
}

}  // namespace
}  // namespace icub::sim
