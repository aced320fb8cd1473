// Dynamics fidelity of the simulator (docs/design.md, simulator): conservation as identities
// at every visited state and as convergence, the CoM acceleration under gravity, the momentum a
// push delivers, and the momentum rate while standing on the compliant contacts.
//
// The identity. For any motion of the floating-base tree, the rate of the centroidal momentum
// (linear, angular about the CoM, world axes) is the sum of the external wrenches about the CoM:
//   A_G(q) vdot + Adot_G(q, v) v = sum_i (f_i, (p_i - c) x f_i) + (m g, 0).
// Joint torques, damping, Coulomb friction and stops are internal and cancel. The simulator's
// vdot (state().vdot) was computed at the state *before* its last physics step, so these tests
// run one physics step per step() call (SimConfig::substeps = 1, period_s = the physics step,
// which makes the same physics steps as the shipped 1 ms / 4) and evaluate the identity at the
// state saved before each call.
//
// Normalised units (stated once, used for every "absolute" tolerance here): a force is divided by
// the robot's weight m g0 (m = 33.06 kg, g0 = 9.81 m/s^2: 324 N), a moment by m g0 L0 with
// L0 = 1 m, a linear momentum by m v0 with v0 = 1 m/s, an angular momentum by m v0 L0.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "sim/posture_hold.hpp"
#include "sim/simulator.hpp"

namespace icub::sim {
namespace {

using model::ConfigVector;
using model::JointVector;
using model::Vec3;
using model::Vec6;
using model::VelocityVector;

constexpr double kG0 = 9.81;           // m/s^2, normalisation only
constexpr double kV0 = 1.0;            // m/s
constexpr double kL0 = 1.0;            // m
constexpr double kIdentityTol = 1e-9;  // normalised units

// Home posture floating at 1 m, turned by a fixed rotation, with a seeded random velocity
// (components uniform in [-scale, scale]).
void floating_start(ConfigVector& q, VelocityVector& v, std::uint64_t seed, double scale) {
  q = model::neutral_configuration();
  q.head<3>() << 0.1, -0.2, 1.0;
  const Eigen::Quaterniond quat(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, 3.0).normalized()));
  q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
  q.tail<model::kNumJoints>() = model::home_posture_rad();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  for (int i = 0; i < model::kNv; ++i) v[i] = u(rng);
}

// Seeded smooth joint torque commands: a sinusoid per joint, amplitude a fraction of the joint's
// torque limit, frequency 0.5-3 Hz, random phase, offset to start from zero (the actuators start
// at zero torque: no start-up transient). Sampled once per step() call (held).
class TorqueProfile {
 public:
  TorqueProfile(const model::Model& m, std::uint64_t seed, double fraction) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int j = 0; j < model::kNumJoints; ++j) {
      amplitude_[j] = fraction * m.torque_limit_Nm[j] * (0.5 + 0.5 * u(rng));
      omega_[j] = 2.0 * std::numbers::pi * (0.5 + 2.5 * u(rng));
      phase_[j] = 2.0 * std::numbers::pi * u(rng);
    }
  }
  JointVector at(double t) const {
    JointVector tau;
    for (int j = 0; j < model::kNumJoints; ++j)
      tau[j] = amplitude_[j] * (std::sin(omega_[j] * t + phase_[j]) - std::sin(phase_[j]));
    return tau;
  }

 private:
  JointVector amplitude_, omega_, phase_;
};

// Centroidal quantities of (q, v) for the identity.
class Centroidal {
 public:
  explicit Centroidal(const model::Model& m) : model_(m), data_(std::make_unique<model::Data>()) {}

  // A_G(q) vdot + Adot_G(q, v) v: the momentum rate the accelerations imply (world, about the CoM).
  Vec6 rate(const ConfigVector& q, const VelocityVector& v, const VelocityVector& vdot) {
    update(q, v);
    const Vec6 a_vdot = data_->A_G * vdot;
    term_size_ = std::max(normalise_rate(a_vdot).cwiseAbs().maxCoeff(),
                          normalise_rate(data_->Adot_G_v).cwiseAbs().maxCoeff());
    return a_vdot + data_->Adot_G_v;
  }
  // The largest of |A_G vdot| and |Adot_G v| (normalised) at the last rate(): the size of the
  // terms that must cancel (or balance the external wrench).
  double term_size() const { return term_size_; }
  // h_G (linear, angular about the CoM; world) at (q, v).
  Vec6 momentum(const ConfigVector& q, const VelocityVector& v) {
    update(q, v);
    return data_->h_G;
  }
  const Vec3& com() const { return data_->p_WCom; }
  double mass() const { return data_->mass_kg; }

  // The same rate normalised: linear / (m g0), angular / (m g0 L0).
  Vec6 normalise_rate(const Vec6& r) const {
    Vec6 out;
    out << r.head<3>() / (mass() * kG0), r.tail<3>() / (mass() * kG0 * kL0);
    return out;
  }
  Vec6 normalise_momentum(const Vec6& h) const {
    Vec6 out;
    out << h.head<3>() / (mass() * kV0), h.tail<3>() / (mass() * kV0 * kL0);
    return out;
  }

 private:
  void update(const ConfigVector& q, const VelocityVector& v) {
    model::forward_kinematics(model_, *data_, q, v);
    model::centroidal_map(model_, *data_);
    model::centroidal_bias(model_, *data_);
  }
  const model::Model& model_;
  std::unique_ptr<model::Data> data_;
  double term_size_ = 0.0;
};

// Sum of body forces (world axes, moments about the world origin) as a wrench about c.
Vec6 wrench_about(const model::BodyForces& f, const Vec3& c) {
  Vec3 force = Vec3::Zero(), moment_O = Vec3::Zero();
  for (const model::Force& fb : f) {
    force += fb.f;
    moment_O += fb.n;
  }
  Vec6 out;
  out << force, moment_O - c.cross(force);
  return out;
}

// True when a joint is beyond a position limit: its stop pushes back.
bool outside_limits(const model::Model& m, const ConfigVector& q) {
  const JointVector qj = q.tail<model::kNumJoints>();
  return (qj.array() > m.q_upper_rad.array()).any() || (qj.array() < m.q_lower_rad.array()).any();
}

SimConfig one_physics_step_per_call(double dt) {
  SimConfig c;
  c.period_s = dt;
  c.substeps = 1;
  return c;
}

struct Worst {
  double value = 0.0;
  double time_s = 0.0;
  void update(double x, double t) {
    if (x > value) {
      value = x;
      time_s = t;
    }
  }
};

// --- Identity without gravity or contact --------------------------------------------------

// Internal forces only (actuators with their lag, URDF damping, Coulomb friction, the stops):
// the momentum rate is zero at every visited state.
TEST(SimDynamics, MomentumRateIsZeroWithoutGravityOrContact) {
  SimConfig cfg = one_physics_step_per_call(0.25e-3);
  cfg.gravity = false;
  cfg.contact_enabled = false;
  cfg.joints.coulomb_Nm = 0.3;  // internal as well: exercise it
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);
  ConfigVector q0;
  VelocityVector v0;
  floating_start(q0, v0, 11, 1.0);
  sim->reset(q0, v0);
  const TorqueProfile profile(sim->model(), 12, 0.3);
  Centroidal cen(sim->model());

  Worst residual;
  double largest_term = 0.0, largest_external = 0.0;
  int steps_with_stops = 0;
  const int n = 8000;  // 2 s
  for (int k = 0; k < n; ++k) {
    const ConfigVector q = sim->state().q;
    const VelocityVector v = sim->state().v;
    sim->set_torque_command(profile.at(sim->state().time_s));
    sim->step();
    const Vec6 r = cen.normalise_rate(cen.rate(q, v, sim->state().vdot));
    residual.update(r.cwiseAbs().maxCoeff(), sim->state().time_s);
    largest_term = std::max(largest_term, cen.term_size());
    largest_external = std::max(
        largest_external, wrench_about(sim->external_forces(), cen.com()).cwiseAbs().maxCoeff());
    if (outside_limits(sim->model(), q)) ++steps_with_stops;
  }
  std::printf(
      "[ dynamics ] no gravity, no contact: max |A_G vdot + Adot_G v| = %.3g (normalised, "
      "at t = %.4f s), largest term %.3g, physics steps with a stop engaged %d of %d\n",
      residual.value, residual.time_s, largest_term, steps_with_stops, n);
  EXPECT_LT(residual.value, kIdentityTol);
  EXPECT_EQ(largest_external, 0.0) << "the simulator applied an external force";
  // The terms that cancel are not small: the identity is not met trivially.
  EXPECT_GT(largest_term, 1e-2);
  EXPECT_TRUE(sim->state().q.allFinite());
}

// --- Convergence of the momentum drift ----------------------------------------------------

// Largest |h_G(t) - h_G(0)| over a run of 10 s (normalised), linear and angular, sampled at every
// controller period, for the shipped 1 ms period with `substeps` physics steps.
struct Drift {
  double linear = 0.0, angular = 0.0;
  double quaternion_norm_err = 0.0;  // max | |quat| - 1 |
};
Drift momentum_drift(int substeps) {
  SimConfig cfg;
  cfg.substeps = substeps;
  cfg.gravity = false;
  cfg.contact_enabled = false;
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);
  ConfigVector q0;
  VelocityVector v0;
  floating_start(q0, v0, 21, 0.5);
  sim->reset(q0, v0);
  const TorqueProfile profile(sim->model(), 22, 0.05);
  Centroidal cen(sim->model());
  const Vec6 h0 = cen.normalise_momentum(cen.momentum(q0, v0));
  Drift d;
  const int periods = static_cast<int>(std::lround(10.0 / cfg.period_s));
  for (int k = 0; k < periods; ++k) {
    sim->set_torque_command(profile.at(k * cfg.period_s));  // same commands for every substeps
    sim->step();
    const Vec6 dh = cen.normalise_momentum(cen.momentum(sim->state().q, sim->state().v)) - h0;
    d.linear = std::max(d.linear, dh.head<3>().norm());
    d.angular = std::max(d.angular, dh.tail<3>().norm());
    d.quaternion_norm_err =
        std::max(d.quaternion_norm_err, std::abs(sim->state().q.segment<4>(3).norm() - 1.0));
  }
  return d;
}

// Semi-implicit Euler conserves momentum only to first order: each physics step h changes h_G by
// O(h^2) (the momentum map A_G(q) is evaluated at q_k while v advances, and vice versa), so over
// a fixed 10 s the drift is C h + O(h^2). Halving h should halve it: ratio 2, with a band
// [1.6, 2.5] for the O(h^2) remainder and for the two runs following slightly different
// trajectories (they differ by O(h) too). A second-order error would give 4, a drift that does
// not come from the step (a modelling error, an external force) 1.
TEST(SimDynamics, MomentumDriftHalvesWhenTheStepHalves) {
  const int n = SimConfig{}.substeps;
  const Drift coarse = momentum_drift(n);
  const Drift fine = momentum_drift(2 * n);
  const double ratio_lin = coarse.linear / fine.linear;
  const double ratio_ang = coarse.angular / fine.angular;
  std::printf(
      "[ dynamics ] 10 s, no gravity, no contact: max drift of linear momentum %.3g (%d "
      "substeps) / %.3g (%d) = ratio %.3f; angular %.3g / %.3g = ratio %.3f (normalised)\n",
      coarse.linear, n, fine.linear, 2 * n, ratio_lin, coarse.angular, fine.angular, ratio_ang);
  // The quaternion is kept unit every physics step.
  EXPECT_LT(std::max(coarse.quaternion_norm_err, fine.quaternion_norm_err), 1e-14);
  EXPECT_GT(ratio_lin, 1.6);
  EXPECT_LT(ratio_lin, 2.5);
  EXPECT_GT(ratio_ang, 1.6);
  EXPECT_LT(ratio_ang, 2.5);
}

// --- Gravity ------------------------------------------------------------------------------

// With gravity and no contact the CoM falls freely: m cddot = m g, and the angular momentum about
// the CoM is unchanged by gravity (it acts at the CoM). Checked at every visited state as the
// identity, and from second differences of the simulated CoM positions.
struct FallResult {
  double identity_lin = 0.0;  // max |cddot - g| from the identity, m/s^2
  double identity_ang = 0.0;  // max |angular momentum rate|, normalised
  double fd = 0.0;            // max |second difference of the CoM / h^2 - g|, m/s^2
  double largest_term = 0.0;  // normalised
  std::vector<Vec3> a_fd;     // second differences at t = k h, k = 1, 2, ... (m/s^2, world)
  int steps_with_stops = 0;
};
FallResult fall(double dt) {
  SimConfig cfg = one_physics_step_per_call(dt);
  cfg.contact_enabled = false;
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);
  ConfigVector q0;
  VelocityVector v0;
  floating_start(q0, v0, 31, 0.5);
  sim->reset(q0, v0);
  const TorqueProfile profile(sim->model(), 32, 0.02);
  Centroidal cen(sim->model());
  const Vec3 g = sim->model().gravity_W;
  FallResult out;
  std::vector<Vec3> com;
  cen.momentum(q0, v0);
  com.push_back(cen.com());
  const int n = static_cast<int>(std::lround(0.5 / dt));
  for (int k = 0; k < n; ++k) {
    const ConfigVector q = sim->state().q;
    const VelocityVector v = sim->state().v;
    sim->set_torque_command(profile.at(sim->state().time_s));
    sim->step();
    const Vec6 r = cen.rate(q, v, sim->state().vdot);
    out.largest_term = std::max(out.largest_term, cen.term_size());
    out.identity_lin =
        std::max(out.identity_lin, (r.head<3>() / cen.mass() - g).cwiseAbs().maxCoeff());
    out.identity_ang =
        std::max(out.identity_ang, cen.normalise_rate(r).tail<3>().cwiseAbs().maxCoeff());
    if (outside_limits(sim->model(), q)) ++out.steps_with_stops;
    cen.momentum(sim->state().q, sim->state().v);
    com.push_back(cen.com());
  }
  for (std::size_t k = 1; k + 1 < com.size(); ++k) {
    const Vec3 a = (com[k + 1] - 2.0 * com[k] + com[k - 1]) / (dt * dt);
    out.a_fd.push_back(a);
    out.fd = std::max(out.fd, (a - g).cwiseAbs().maxCoeff());
  }
  return out;
}

// Identity: to 1e-9 (m/s^2 for the CoM acceleration, 1e-10 g; normalised for the angular part).
// Finite differences: for semi-implicit Euler, c_{k+1} - c_k = h J(q_k) v_{k+1} + h^2/2 H(q_k)[v,
// v]
// + O(h^3), so a_k = (c_{k+1} - 2 c_k + c_{k-1}) / h^2 = J vdot + Jdot v + O(h) = g + e(t) h +
// O(h^2): first order, with e(t) set by the joint motion (about 1 m/s^3 here, every joint
// starting at up to 0.5 rad/s under sinusoids of up to 2% of its torque limit), nothing a
// priori tighter. So the test checks that the error halves with the step (ratio in [1.6, 2.5], as
// for the drift) and that Richardson extrapolation at the common sample times,
// 2 a(h/2) - a(h) = g + O(h^2), removes at least 95% of it: an error that does not vanish with h
// (a CoM that does not fall at g) fails both. The expansion needs a motion smooth in time, so no
// joint may reach a stop (checked: a stop's onset is a kink).
TEST(SimDynamics, ComAccelerationIsGravity) {
  const double h = SimConfig{}.period_s / SimConfig{}.substeps;
  const FallResult coarse = fall(h);
  const FallResult fine = fall(0.5 * h);
  const Vec3 g = model::icub_model().gravity_W;
  double richardson = 0.0;
  for (std::size_t k = 0; k < coarse.a_fd.size() && 2 * k + 1 < fine.a_fd.size(); ++k) {
    // coarse.a_fd[k] is at t = (k + 1) h, fine.a_fd[2k + 1] at (2k + 2) h / 2.
    richardson = std::max(richardson,
                          (2.0 * fine.a_fd[2 * k + 1] - coarse.a_fd[k] - g).cwiseAbs().maxCoeff());
  }
  std::printf(
      "[ dynamics ] gravity, no contact: max |cddot - g| from the identity %.3g m/s^2, "
      "max angular momentum rate %.3g (normalised), largest term %.3g; second "
      "differences of the CoM: max error %.3g m/s^2 (h = %g s), %.3g (h/2), ratio %.3f, "
      "Richardson-extrapolated %.3g m/s^2\n",
      std::max(coarse.identity_lin, fine.identity_lin),
      std::max(coarse.identity_ang, fine.identity_ang), coarse.largest_term, coarse.fd, h, fine.fd,
      coarse.fd / fine.fd, richardson);
  for (const FallResult* r : {&coarse, &fine}) {
    EXPECT_LT(r->identity_lin, kIdentityTol);
    EXPECT_LT(r->identity_ang, kIdentityTol);
    EXPECT_GT(r->largest_term, 1e-2);
  }
  EXPECT_EQ(coarse.steps_with_stops + fine.steps_with_stops, 0);
  EXPECT_GT(coarse.fd / fine.fd, 1.6);
  EXPECT_LT(coarse.fd / fine.fd, 2.5);
  EXPECT_LT(richardson, 0.05 * coarse.fd);
}

// --- Identity with contact ----------------------------------------------------------------

// Standing on the compliant contacts under the PD posture hold: the momentum rate equals the
// contact wrenches the simulator reports (external_forces()) plus the weight, at every state.
TEST(SimDynamics, MomentumRateEqualsContactWrenchesAndWeightWhileStanding) {
  const SimConfig cfg = one_physics_step_per_call(0.25e-3);
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);
  sim->reset_standing(model::home_posture_rad());
  PostureHold hold(sim->model(), model::home_posture_rad());
  Centroidal cen(sim->model());
  Worst residual;
  double largest_external = 0.0;
  int min_contacts = kNumContacts;
  const int n = 4000;  // 1 s
  for (int k = 0; k < n; ++k) {
    const ConfigVector q = sim->state().q;
    const VelocityVector v = sim->state().v;
    sim->set_torque_command(hold.update(q, v));
    sim->step();
    const Vec6 rate = cen.rate(q, v, sim->state().vdot);
    Vec6 expected = wrench_about(sim->external_forces(), cen.com());
    expected.head<3>() += cen.mass() * sim->model().gravity_W;
    residual.update(cen.normalise_rate(rate - expected).cwiseAbs().maxCoeff(), sim->state().time_s);
    largest_external = std::max(
        largest_external,
        cen.normalise_rate(wrench_about(sim->external_forces(), cen.com())).cwiseAbs().maxCoeff());
    if (k >= n / 2) {
      int in_contact = 0;
      for (const ContactPoint& c : sim->state().contacts) in_contact += c.in_contact ? 1 : 0;
      min_contacts = std::min(min_contacts, in_contact);
    }
  }
  std::printf(
      "[ dynamics ] standing: max |rate - (contact wrenches + m g)| = %.3g (normalised, "
      "t = %.4f s), largest contact wrench %.3g, fewest contacts in the last 0.5 s %d\n",
      residual.value, residual.time_s, largest_external, min_contacts);
  EXPECT_LT(residual.value, kIdentityTol);
  EXPECT_GT(largest_external, 0.5) << "the robot should stand on its contacts";
  EXPECT_EQ(min_contacts, kNumContacts);
}

// --- Push impulse -------------------------------------------------------------------------

// A push of force F along a world direction for [start, start + duration), gravity and contact
// off, robot at rest. Two statements:
//  - Delivered impulse. The momentum rate of each physics step is the push force (the identity),
//    so sum_k h (A_G vdot + Adot_G v)_k is the impulse the dynamics received. It must equal
//    F duration direction to 1e-9 relative: the simulator has to apply exactly the specified
//    rectangular profile over the sub-steps, whatever the window's alignment with them.
//  - Momentum change of the state. h_G(end) - h_G(start) differs from the delivered impulse by the
//    integrator's momentum drift (first order, see MomentumDriftHalvesWhenTheStepHalves), here
//    small because the push starts from rest: checked below 5e-4 of the impulse at the shipped
//    step (a fifth of what one sub-step too many or too few would give for the longest window,
//    h / duration = 2.5e-3), and halving with the step (ratio in [1.6, 2.5]).
struct PushResult {
  double delivered_err = 0.0;  // |sum h rate - J| / |J|
  double state_err = 0.0;      // |delta linear momentum - J| / |J|
  double rate_identity = 0.0;  // max |momentum rate - push wrench about the CoM|, normalised
};
PushResult push_run(double dt, const Push& push) {
  SimConfig cfg = one_physics_step_per_call(dt);
  cfg.gravity = false;
  cfg.contact_enabled = false;
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);
  ConfigVector q0;
  VelocityVector v0;
  floating_start(q0, v0, 41, 0.0);
  sim->reset(q0, v0);
  EXPECT_TRUE(sim->add_push(push));
  Centroidal cen(sim->model());
  const Vec3 J = push.impulse_Ns() * push.direction_W.normalized();
  const Vec6 h_start = cen.momentum(q0, v0);
  Vec3 delivered = Vec3::Zero();
  PushResult out;
  const double t_end = push.start_s + push.duration_s + 0.02;
  while (sim->state().time_s < t_end) {
    const ConfigVector q = sim->state().q;
    const VelocityVector v = sim->state().v;
    sim->step();
    const Vec6 rate = cen.rate(q, v, sim->state().vdot);
    delivered += dt * rate.head<3>();
    const Vec6 ext = wrench_about(sim->external_forces(), cen.com());
    out.rate_identity =
        std::max(out.rate_identity, cen.normalise_rate(rate - ext).cwiseAbs().maxCoeff());
  }
  const Vec6 h_end = cen.momentum(sim->state().q, sim->state().v);
  out.delivered_err = (delivered - J).norm() / J.norm();
  out.state_err = (h_end.head<3>() - h_start.head<3>() - J).norm() / J.norm();
  return out;
}

Push chest_push(double start_s, double duration_s) {
  Push p;  // body -1: the chest
  p.p_BPoint = Vec3(0.05, 0.02, 0.1);
  p.direction_W = Vec3(0.3, 1.0, -0.2).normalized();
  p.force_N = 60.0;
  p.start_s = start_s;
  p.duration_s = duration_s;
  return p;
}

TEST(SimPush, KnownImpulseChangesTheLinearMomentumByIt) {
  const double h = SimConfig{}.period_s / SimConfig{}.substeps;
  // Windows as scenarios write them (on controller periods: 0.2 s + 0.1 s is one where the
  // sub-step times, accumulated in floating point, straddle the window's ends), one that is not
  // aligned with the sub-steps at all, and a short one.
  const Push pushes[] = {chest_push(0.2, 0.1), chest_push(0.05, 0.05), chest_push(0.10013, 0.0371),
                         chest_push(0.03, 0.004)};
  for (const Push& p : pushes) {
    const PushResult coarse = push_run(h, p);
    const PushResult fine = push_run(0.5 * h, p);
    std::printf(
        "[ dynamics ] push %.0f N on the chest, [%g, %g) s, impulse %.4g N s: delivered "
        "impulse error %.3g (relative); state momentum change error %.3g (h), %.3g (h/2), "
        "ratio %.3f; max momentum-rate residual %.3g (normalised)\n",
        p.force_N, p.start_s, p.start_s + p.duration_s, p.impulse_Ns(), coarse.delivered_err,
        coarse.state_err, fine.state_err, coarse.state_err / fine.state_err,
        std::max(coarse.rate_identity, fine.rate_identity));
    EXPECT_LT(coarse.delivered_err, 1e-9) << "window start " << p.start_s;
    EXPECT_LT(fine.delivered_err, 1e-9) << "window start " << p.start_s;
    EXPECT_LT(coarse.rate_identity, kIdentityTol);
    EXPECT_LT(coarse.state_err, 5e-4);
    EXPECT_GT(coarse.state_err / fine.state_err, 1.6);
    EXPECT_LT(coarse.state_err / fine.state_err, 2.5);
  }
}

// The URDF's velocity limits, enforced: a knee driven by a constant torque (no gravity, no
// contact, floating) stops accelerating at its limit; without them it passes it far.
double fastest_knee_radps(bool velocity_limits, int& limited_steps) {
  SimConfig cfg = one_physics_step_per_call(0.25e-3);
  cfg.gravity = false;
  cfg.contact_enabled = false;
  cfg.joints.velocity_limits = velocity_limits;
  auto sim = std::make_unique<Simulator>(model::icub_model(), cfg);
  ConfigVector q0;
  VelocityVector v0;
  floating_start(q0, v0, 3, 0.0);
  sim->reset(q0, v0);
  const int knee = model::joint_index("r_knee");
  model::JointVector tau = model::JointVector::Zero();
  tau[knee] = -0.5 * sim->model().torque_limit_Nm[knee];  // flexing, away from the stop
  double fastest = 0.0;
  limited_steps = 0;
  for (int k = 0; k < 600; ++k) {  // 0.15 s
    sim->set_torque_command(tau);
    sim->step();
    fastest = std::max(fastest, std::abs(sim->state().v[6 + knee]));
    if (sim->state().velocity_limited_joints > 0) ++limited_steps;
  }
  return fastest;
}

TEST(SimJoints, TheVelocityLimitsHoldAJointDrivenPastThem) {
  const int knee = model::joint_index("r_knee");
  const double limit = model::icub_model().velocity_limit_radps[knee];
  EXPECT_NEAR(limit, 7.64, 0.01);  // the URDF's
  int limited = 0;
  const double free_speed = fastest_knee_radps(false, limited);
  EXPECT_EQ(limited, 0);
  EXPECT_GT(free_speed, 1.5 * limit);
  const double held = fastest_knee_radps(true, limited);
  EXPECT_GT(limited, 100);
  EXPECT_LT(held, 1.02 * limit);
  EXPECT_GT(held, 0.99 * limit);
}

}  // namespace
}  // namespace icub::sim
