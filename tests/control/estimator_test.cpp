// The state estimator (control/estimator.hpp) against the simulator's ground truth, through the
// simulator's sensor models (default noise, IMU heading and gyro bias): standing accuracy of the
// base, CoM, foot forces and CoPs; CoM velocity and ICP in motion, with thresholds derived from
// the filter delay and the sensor noise; the joint-velocity filter's delay and noise reduction;
// contact hysteresis and re-anchoring without jumps; input faults; no heap; config validation.
//
// The robot starts at the static equilibrium of the contact springs
// (sim::settled_standing_configuration) and stands 1.2 s under the posture hold before the
// estimator's first tick: from the touching pose of reset_standing it rocks onto its heels during
// the first 0.2 s, whose mean angular velocity (about 8 mrad/s, tests/sim/standing_test.cpp) the
// gyro-bias window would take for bias.
#include "control/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "control/command.hpp"
#include "model/centroidal.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "sim/posture_hold.hpp"
#include "sim/scenario.hpp"
#include "sim/sensors.hpp"
#include "sim/simulator.hpp"
#include "tests/tools/alloc_counter.hpp"
#include "tests/tools/sim_sensor_state.hpp"

namespace icub::control {
namespace {

using model::Mat3;
using model::Vec3;
constexpr double kDt = 1e-3;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kNj = model::kNumJoints;

// Sanitised builds (about 10x slower) run shorter: fewer standing ticks, a shorter motion run (the
// push at 0.5 s included), the lift-off profile at twice the speed.
#if defined(ICUB_SANITIZED)
constexpr int kStandingTicks = 300;
constexpr double kMotion_s = 1.0;
constexpr double kProfile = 0.5;
#else
constexpr int kStandingTicks = 1000;
constexpr double kMotion_s = 3.0;
constexpr double kProfile = 1.0;
#endif

// --- ground truth helpers ------------------------------------------------------------------------

Mat3 base_rotation(const model::ConfigVector& q) {
  return Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
}

double rotation_angle(const Mat3& A, const Mat3& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

double yaw_of(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  return 2.0 * std::atan2(q.z(), q.w());
}

struct Truth {
  Vec3 p_WB, p_WCom, v_WCom;
  Mat3 R_WB;
  Vec3 omega_WB, v_WB;
  std::array<double, 2> normal_N{};      // sum of the foot's corner forces, z
  std::array<Eigen::Vector2d, 2> cop{};  // CoP of the corner forces, world xy
};

Truth truth_of(const sim::Simulator& sim) {
  const model::Model& m = sim.model();
  const sim::SimState& s = sim.state();
  auto d = std::make_unique<model::Data>();
  model::forward_kinematics(m, *d, s.q, s.v);
  model::centroidal_bias(m, *d);
  Truth t;
  t.p_WB = s.q.head<3>();
  t.R_WB = base_rotation(s.q);
  t.v_WB = s.v.head<3>();
  t.omega_WB = s.v.segment<3>(3);
  t.p_WCom = d->p_WCom;
  t.v_WCom = d->v_WCom;
  for (int f = 0; f < 2; ++f) {
    // Corner positions where the last physics sub-step applied the forces.
    const model::Se3& X =
        model::frame_pose(sim.data(), model::sole_frame(static_cast<model::Foot>(f)));
    double fz = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (int k = 4 * f; k < 4 * f + 4; ++k) {
      const sim::ContactPoint& c = s.contacts[k];
      if (!c.in_contact) continue;
      fz += c.force_W.z();
      moment += c.force_W.z() * X.act(sim::Simulator::contact_corner(k)).head<2>();
    }
    t.normal_N[f] = fz;
    t.cop[f] = fz > 0.0 ? Eigen::Vector2d(moment / fz) : Eigen::Vector2d::Zero();
  }
  return t;
}

// The robot settled on its feet, 1.2 s after the static-equilibrium start (simulated once).
const sim::Simulator& settled_sim() {
  static const std::unique_ptr<sim::Simulator> sim = [] {
    const model::Model& m = model::icub_model();
    auto s = std::make_unique<sim::Simulator>(m, sim::SimConfig{});
    s->reset(sim::settled_standing_configuration(m, sim::SimConfig{}, model::home_posture_rad()),
             model::VelocityVector::Zero());
    sim::PostureHold hold(m, model::home_posture_rad());
    for (int k = 0; k < 1200; ++k) {
      s->set_torque_command(hold.update(s->state().q, s->state().v));
      s->step();
    }
    return s;
  }();
  return *sim;
}

// Estimator config whose initial pose is the simulator's at this instant: heading of the left
// sole and the soles' midpoint.
EstimatorConfig config_at(const sim::Simulator& sim) {
  auto d = std::make_unique<model::Data>();
  model::forward_kinematics(sim.model(), *d, sim.state().q);
  const model::Se3& L = model::frame_pose(*d, model::Frame::kLeftSole);
  const model::Se3& R = model::frame_pose(*d, model::Frame::kRightSole);
  EstimatorConfig c;
  c.initial_xy_m = (0.5 * (L.p + R.p)).head<2>();
  c.initial_yaw_rad = yaw_of(L.R);
  return c;
}

sim::SensorConfig biased_sensors() {
  sim::SensorConfig c;  // default noise
  c.imu_heading_rad = 0.7;
  c.imu_gyro_radps.bias = 0.01;
  return c;
}

// The simulator under the posture hold, its sensors, and the estimator. The hold's reference is
// moved by adding kp * offset to its torques (exactly a moved reference).
struct Rig {
  explicit Rig(const sim::SensorConfig& sensor_config = biased_sensors())
      : sim(std::make_unique<sim::Simulator>(settled_sim())),
        hold(std::make_unique<sim::PostureHold>(model::icub_model(), model::home_posture_rad())),
        sensors(std::make_unique<sim::SensorModel>(model::icub_model(), sensor_config)),
        est(std::make_unique<Estimator>(model::icub_model(), config_at(*sim))),
        data(std::make_unique<model::Data>()) {}

  // One period: hold, simulate, sample, optionally edit the input, estimate.
  void tick() {
    model::JointVector tau = hold->update(sim->state().q, sim->state().v);
    tau += hold->gains().kp_Nmprad * reference_offset;
    sim->set_torque_command(tau);
    sim->step();
    sensors->sample(*sim, readings);
    testing::to_sensor_state(readings, sim->state().time_s, input);
    if (encoder_velocity) {
      // The boards' velocity as a plain difference of 1 icubdeg encoder readings.
      if (have_last_encoder) {
        input.joint_velocity_radps = (input.joint_position_rad - last_encoder) / kDt;
      } else {
        input.joint_velocity_radps.setZero();
      }
      last_encoder = input.joint_position_rad;
      have_last_encoder = true;
    }
    if (edit_input) edit_input(input);
    est->update(input, *data);
  }
  void run_until_ready() {
    for (int k = 0; k < 1000 && !est->state().ready; ++k) tick();
    ASSERT_TRUE(est->state().ready);
  }
  const EstimatedState& state() const { return est->state(); }

  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<sim::PostureHold> hold;
  std::unique_ptr<sim::SensorModel> sensors;
  std::unique_ptr<Estimator> est;
  std::unique_ptr<model::Data> data;
  sim::SensorReadings readings;
  SensorState input;
  model::JointVector reference_offset = model::JointVector::Zero();
  bool encoder_velocity = false;
  bool have_last_encoder = false;
  model::JointVector last_encoder = model::JointVector::Zero();
  std::function<void(SensorState&)> edit_input;
};

bool all_finite(const EstimatedState& s) {
  bool ok = s.q.allFinite() && s.v.allFinite() && s.p_WCom.allFinite() && s.v_WCom.allFinite() &&
            std::isfinite(s.com_height_m) && std::isfinite(s.omega0) && s.icp_W.allFinite() &&
            s.cop_W.allFinite() && s.gyro_bias_radps.allFinite();
  for (const FootEstimate& f : s.feet) {
    ok = ok && f.force_W.allFinite() && f.torque_W.allFinite() && f.cop_W.allFinite() &&
         f.cop_sole.allFinite() && std::isfinite(f.normal_force_N) && f.anchor_W.allFinite();
  }
  return ok;
}

double rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double e : x) s += e * e;
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

// --- 1. standing still
// -----------------------------------------------------------------------------

TEST(Estimator, StandingStillMatchesTheSimulator) {
  Rig rig;
  const int window = 200;  // gyro_bias_window_s / period_s
  for (int k = 1; k < window; ++k) {
    rig.tick();
    ASSERT_FALSE(rig.state().ready) << "tick " << k;
  }
  rig.tick();
  ASSERT_TRUE(rig.state().ready);

  const double weight = model::icub_model().total_mass_kg * 9.81;
  double bias_err = (rig.state().gyro_bias_radps - Vec3::Constant(0.01)).norm();
  double max_p = 0.0, max_R = 0.0, max_com = 0.0, max_fn = 0.0, max_cop = 0.0, max_sum = 0.0;
  double mean_sum = 0.0;
  constexpr int kTicks = kStandingTicks;
  for (int k = 0; k < kTicks; ++k) {
    rig.tick();
    const EstimatedState& s = rig.state();
    const Truth t = truth_of(*rig.sim);
    ASSERT_TRUE(all_finite(s));
    EXPECT_EQ(s.faults, 0u);
    max_p = std::max(max_p, (s.q.head<3>() - t.p_WB).norm());
    max_R = std::max(max_R, rotation_angle(base_rotation(s.q), t.R_WB));
    max_com = std::max(max_com, (s.p_WCom - t.p_WCom).norm());
    double sum = 0.0;
    for (int f = 0; f < 2; ++f) {
      ASSERT_TRUE(s.feet[f].in_contact);
      max_fn = std::max(max_fn, std::abs(s.feet[f].normal_force_N / t.normal_N[f] - 1.0));
      max_cop = std::max(max_cop, (s.feet[f].cop_W.head<2>() - t.cop[f]).norm());
      EXPECT_NEAR(s.feet[f].cop_W.z(), 0.0, 1e-3);
      sum += s.feet[f].normal_force_N;
    }
    max_sum = std::max(max_sum, std::abs(sum / weight - 1.0));
    mean_sum += (sum / weight - 1.0) / kTicks;
  }
  std::printf(
      "standing: gyro bias error %.2e rad/s; max errors: base %.3f mm, orientation %.3f "
      "mrad, CoM %.3f mm, foot normal force %.2f %%, CoP %.3f mm, force sum %.2f %% "
      "(mean %.3f %%)\n",
      bias_err, 1e3 * max_p, 1e3 * max_R, 1e3 * max_com, 100.0 * max_fn, 1e3 * max_cop,
      100.0 * max_sum, 100.0 * mean_sum);
  EXPECT_LT(bias_err, 2e-3);
  EXPECT_LT(max_p, 1e-3);
  EXPECT_LT(max_R, 3e-3);
  EXPECT_LT(max_com, 1.5e-3);
  EXPECT_LT(max_fn, 0.02);
  EXPECT_LT(max_cop, 2e-3);
  EXPECT_LT(max_sum, 0.01);
  // The IMU's heading (0.7 rad) is gone: the estimate is in the simulator's world frame.
  EXPECT_NEAR(yaw_of(base_rotation(rig.state().q)), yaw_of(truth_of(*rig.sim).R_WB), 3e-3);
}

// The initial world frame: with the defaults, where reset_standing places the robot.
TEST(Estimator, DefaultInitialPoseIsResetStanding) {
  const model::Model& m = model::icub_model();
  auto sim = std::make_unique<sim::Simulator>(m, sim::SimConfig{});
  sim->reset_standing(model::home_posture_rad());
  sim::PostureHold hold(m, model::home_posture_rad());
  sim->set_torque_command(hold.update(sim->state().q, sim->state().v));
  sim->step();
  sim::SensorConfig sc;
  sc.imu_orientation_rad = {};
  sc.encoder_rad = {};
  sim::SensorModel sensors(m, sc);
  sim::SensorReadings r;
  sensors.sample(*sim, r);
  Estimator est(m, EstimatorConfig{});
  auto d = std::make_unique<model::Data>();
  est.update(testing::to_sensor_state(r, 0.0), *d);
  EXPECT_LT((est.state().q.head<3>() - sim->state().q.head<3>()).norm(), 2e-5);
  EXPECT_LT(rotation_angle(base_rotation(est.state().q), base_rotation(sim->state().q)), 1e-5);
}

// --- 2. motion
// --------------------------------------------------------------------------------------

// Impulse response of the joint-velocity filter (unit impulse), long enough to have decayed.
std::vector<double> filter_impulse_response() {
  const EstimatorConfig c;
  const double pole =
      2.0 * std::numbers::pi * c.joint_velocity_cutoff_hz / std::sqrt(std::sqrt(2.0) - 1.0);
  const double a = 1.0 - std::exp(-pole * c.period_s);
  std::vector<double> h;
  double y1 = 0.0, y2 = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double u = k == 0 ? 1.0 : 0.0;
    y1 += a * (u - y1);
    y2 += a * (y1 - y2);
    h.push_back(y2);
  }
  return h;
}

struct MotionResult {
  double v_com_rms = 0.0, icp_rms = 0.0, omega_rms = 0.0, v_base_rms = 0.0;
  double v_com_expected = 0.0, icp_expected = 0.0, omega_expected = 0.0;
  double v_com_peak = 0.0;
};

// Sways the robot forward and back on its ankles (posture reference, 2 deg at 0.8 Hz) and pushes
// it sideways (1.5 N s at the chest), then compares with the truth. Expected RMS errors: the
// filter delay tau times the RMS acceleration (the whole velocity estimate is delayed alike),
// plus the noise propagated through the filter from the gyro (through the CoM height) and, with
// encoder differences, from the joint velocities (through the contact-consistent CoM map).
MotionResult run_motion(bool encoder_velocity) {
  Rig rig;
  rig.encoder_velocity = encoder_velocity;
  rig.run_until_ready();
  const double t0 = rig.sim->state().time_s;
  sim::Push push;
  push.direction_W = Vec3::UnitY();
  push.force_N = 15.0;
  push.start_s = t0 + 0.5;
  push.duration_s = 0.1;
  EXPECT_TRUE(rig.sim->add_push(push));
  const int ankles[] = {model::joint_index("l_ankle_pitch"), model::joint_index("r_ankle_pitch")};
  const double tau = rig.est->joint_velocity_delay_s();

  std::vector<double> e_v, e_icp, e_w, e_vb, acc, ang_acc;
  Truth prev = truth_of(*rig.sim);
  double joint_noise_var = 0.0;  // raw joint velocity error, mean square over joints and ticks
  double map_sq = 0.0;           // sum of squares of the CoM map's x and y rows, mean over samples
  int map_samples = 0;
  const int n = static_cast<int>(kMotion_s / kDt);
  MotionResult r;
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    for (int j : ankles) {
      rig.reference_offset[j] = 2.0 * kDeg * std::sin(2.0 * std::numbers::pi * 0.8 * t);
    }
    rig.tick();
    const EstimatedState& s = rig.state();
    const Truth tr = truth_of(*rig.sim);
    for (int f = 0; f < 2; ++f) EXPECT_TRUE(s.feet[f].in_contact) << "t " << t;
    if (k >= 100) {  // the filter has settled
      const double w0 = std::sqrt(9.81 / tr.p_WCom.z());
      const Eigen::Vector2d icp = tr.p_WCom.head<2>() + tr.v_WCom.head<2>() / w0;
      e_v.push_back((s.v_WCom - tr.v_WCom).norm());
      e_icp.push_back((s.icp_W - icp).norm());
      e_w.push_back((s.v.segment<3>(3) - tr.omega_WB).norm());
      e_vb.push_back((s.v.head<3>() - tr.v_WB).norm());
      acc.push_back(((tr.v_WCom - prev.v_WCom) / kDt).norm());
      ang_acc.push_back(((tr.omega_WB - prev.omega_WB) / kDt).norm());
      r.v_com_peak = std::max(r.v_com_peak, tr.v_WCom.norm());
      const model::JointVector dq = rig.input.joint_velocity_radps - rig.sim->state().v.tail<kNj>();
      joint_noise_var += dq.squaredNorm() / kNj;
    }
    prev = tr;
    if (k % 100 == 0) {
      // v_com = (J_com,j - mean over the feet of J_sole,j) qdot with the base at the identity:
      // the joints' share of the CoM velocity when the base follows the stance feet.
      model::ConfigVector q = rig.sim->state().q;
      q.head<3>().setZero();
      q.segment<4>(3) << 0.0, 0.0, 0.0, 1.0;
      auto d = std::make_unique<model::Data>();
      model::forward_kinematics(model::icub_model(), *d, q);
      model::centroidal_map(model::icub_model(), *d);
      model::FrameJacobian JL, JR;
      model::frame_jacobian(model::icub_model(), *d, model::Frame::kLeftSole, JL);
      model::frame_jacobian(model::icub_model(), *d, model::Frame::kRightSole, JR);
      const Eigen::Matrix<double, 3, kNj> M =
          d->J_WCom.rightCols<kNj>() - 0.5 * (JL + JR).topRows<3>().rightCols<kNj>();
      map_sq += M.topRows<2>().squaredNorm();
      ++map_samples;
    }
  }
  joint_noise_var /= static_cast<double>(e_v.size());
  map_sq /= map_samples;

  // Noise gains of the filter: white noise (gyro) passes sqrt(sum h^2); encoder differences are
  // blue (differenced quantisation), of which it passes sqrt(sum (h[k] - h[k-1])^2 / 2).
  const std::vector<double> h = filter_impulse_response();
  double blue = 0.0, white = 0.0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double dh = h[k] - (k > 0 ? h[k - 1] : 0.0);
    blue += dh * dh / 2.0;
    white += h[k] * h[k];
  }
  const double joint_gain = encoder_velocity ? std::sqrt(blue) : std::sqrt(white);
  const double gyro_sigma = 0.002;  // SensorConfig default, per axis
  const double gyro_noise = std::sqrt(white) * gyro_sigma * 0.56 * std::sqrt(2.0);  // x, y
  // E|M n|^2 = sigma^2 * sum of the squared entries of M.
  const double joint_noise = joint_gain * std::sqrt(joint_noise_var * map_sq);
  const double delay_error = tau * rms(acc);
  r.v_com_expected =
      std::sqrt(delay_error * delay_error + gyro_noise * gyro_noise + joint_noise * joint_noise);
  // ICP: the CoM velocity error over omega0, plus the CoM position error (standing: < 0.2 mm in
  // x, y; 0.3 mm allowed here).
  r.icp_expected = r.v_com_expected / std::sqrt(9.81 / 0.56) + 0.3e-3;
  const double omega_delay = tau * rms(ang_acc);
  const double omega_noise = std::sqrt(white) * gyro_sigma * std::sqrt(3.0);
  r.omega_expected = std::sqrt(omega_delay * omega_delay + omega_noise * omega_noise);
  r.v_com_rms = rms(e_v);
  r.icp_rms = rms(e_icp);
  r.omega_rms = rms(e_w);
  r.v_base_rms = rms(e_vb);
  std::printf(
      "motion (%s velocities): peak CoM speed %.3f m/s, RMS CoM acceleration %.3f m/s^2; "
      "RMS errors: CoM velocity %.2f mm/s (expected %.2f: delay %.2f, gyro %.2f, joints "
      "%.2f), ICP %.3f mm (expected %.3f), base angular velocity %.2f mrad/s (expected "
      "%.2f), base linear velocity %.2f mm/s; raw joint velocity noise %.4f rad/s\n",
      encoder_velocity ? "encoder-difference" : "boards'", r.v_com_peak, rms(acc),
      1e3 * r.v_com_rms, 1e3 * r.v_com_expected, 1e3 * delay_error, 1e3 * gyro_noise,
      1e3 * joint_noise, 1e3 * r.icp_rms, 1e3 * r.icp_expected, 1e3 * r.omega_rms,
      1e3 * r.omega_expected, 1e3 * r.v_base_rms, std::sqrt(joint_noise_var));
  return r;
}

TEST(Estimator, ComVelocityAndIcpInMotion) {
  const MotionResult r = run_motion(false);
  EXPECT_GT(r.v_com_peak, 0.03);  // the motion is real
  EXPECT_LT(r.v_com_rms, 1.5 * r.v_com_expected);
  EXPECT_LT(r.icp_rms, 1.5 * r.icp_expected);
  EXPECT_LT(r.omega_rms, 1.5 * r.omega_expected);
}

// The boards' velocities replaced by plain differences of the 1 icubdeg encoders (0.1 rad/s
// steps): the filter keeps the ICP error at the delay's share.
TEST(Estimator, ComVelocityAndIcpWithEncoderDifferences) {
  const MotionResult r = run_motion(true);
  EXPECT_LT(r.v_com_rms, 1.5 * r.v_com_expected);
  EXPECT_LT(r.icp_rms, 1.5 * r.icp_expected);
  EXPECT_LT(r.omega_rms, 1.5 * r.omega_expected);
}

// --- joint-velocity filter (synthetic input) ----------------------------------------------------

// A standing-like input: home posture, level IMU, feet loaded.
SensorState still_input() {
  SensorState s;
  s.joint_position_rad = model::home_posture_rad();
  for (FtMeasurement& ft : s.foot_ft) ft.force_N = Vec3(0.0, 0.0, -160.0);  // sensor z down
  return s;
}

TEST(Estimator, JointVelocityFilterDelayStepAndNoise) {
  const model::Model& m = model::icub_model();
  auto d = std::make_unique<model::Data>();
  const int j = model::joint_index("l_knee");
  Estimator est(m, EstimatorConfig{});
  const double tau = est.joint_velocity_delay_s();
  std::printf("joint velocity filter: cutoff %.1f Hz, delay %.2f ms\n",
              est.config().joint_velocity_cutoff_hz, 1e3 * tau);
  EXPECT_NEAR(tau, 9.3e-3, 0.1e-3);

  // Ramp (constant acceleration): the output lags by exactly the delay.
  SensorState s = still_input();
  const double a = 2.0;  // rad/s^2
  for (int k = 0; k < 300; ++k) {
    s.joint_velocity_radps[j] = a * k * kDt;
    est.update(s, *d);
  }
  EXPECT_NEAR(est.state().v[6 + j], a * (299 * kDt - tau), 1e-6);

  // Step: monotonic, no overshoot; 1 % settling within 6 delays.
  est.reset();
  s = still_input();
  est.update(s, *d);
  double last = 0.0;
  int settled = -1;
  for (int k = 0; k < 200; ++k) {
    s.joint_velocity_radps[j] = 1.0;
    est.update(s, *d);
    const double y = est.state().v[6 + j];
    EXPECT_GE(y, last - 1e-15);
    EXPECT_LE(y, 1.0 + 1e-12);
    if (settled < 0 && y > 0.99) settled = k + 1;
    last = y;
  }
  EXPECT_GT(settled, 0);
  EXPECT_LT(settled * kDt, 6.0 * tau);

  // -3 dB at the cutoff (the discretisation moves it by about 1 %).
  est.reset();
  const double fc = est.config().joint_velocity_cutoff_hz;
  double peak = 0.0;
  for (int k = 0; k < 1000; ++k) {
    s.joint_velocity_radps[j] = std::sin(2.0 * std::numbers::pi * fc * k * kDt);
    est.update(s, *d);
    if (k > 500) peak = std::max(peak, est.state().v[6 + j]);
  }
  EXPECT_NEAR(peak, std::sqrt(0.5), 0.02);

  // Encoder differences of a 1 Hz, 0.2 rad sine (peak 1.26 rad/s): the filter removes the 1 icubdeg
  // steps (0.096 rad/s) down to the error its delay makes on the signal.
  est.reset();
  const double quantum = 2.0 * std::numbers::pi / 65536.0;
  double last_enc = 0.0, raw_sq = 0.0, filt_sq = 0.0;
  int count = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kDt;
    const double q = 0.2 * std::sin(2.0 * std::numbers::pi * t) + 0.3;
    const double enc = quantum * std::round(q / quantum);
    s.joint_velocity_radps[j] = k == 0 ? 0.0 : (enc - last_enc) / kDt;
    last_enc = enc;
    est.update(s, *d);
    if (k > 500) {
      const double w = 2.0 * std::numbers::pi;
      const double truth_delayed = 0.2 * w * std::cos(w * (t - 0.5 * kDt - tau));
      raw_sq += std::pow(s.joint_velocity_radps[j] - 0.2 * w * std::cos(w * (t - 0.5 * kDt)), 2);
      filt_sq += std::pow(est.state().v[6 + j] - truth_delayed, 2);
      ++count;
    }
  }
  const double raw_rms = std::sqrt(raw_sq / count), filt_rms = std::sqrt(filt_sq / count);
  std::printf(
      "encoder-difference noise: raw %.4f rad/s RMS, filtered %.5f rad/s RMS (about the "
      "delayed truth)\n",
      raw_rms, filt_rms);
  EXPECT_LT(filt_rms, 0.05 * raw_rms);
}

// --- 3. lift-off and touchdown ------------------------------------------------------------------

// The right foot's F/T contact wrench is scaled by a profile (1 -> 0 over 0.2 s, 0 for 0.3 s, back
// to 1 over 0.2 s) on top of the standing simulation, noise included; meanwhile the right knee's
// encoder drifts by 0.5 deg during the first double support (as a foot slipping would), so the
// two feet disagree by about 2 mm about where the base is when the right foot lifts off.
TEST(Estimator, ContactHysteresisAndReanchoringWithoutJumps) {
  Rig rig;
  rig.run_until_ready();
  const int knee = model::joint_index("r_knee");
  const model::RawFtSensor& load = model::generated::kFtSensors[1];
  ASSERT_EQ(std::string(load.name), "r_foot_ft_sensor");
  double scale = 1.0, knee_offset = 0.0;
  rig.edit_input = [&](SensorState& s) {
    // Unloaded reading: the load's weight only, sensor frame, about the sensor origin.
    const model::Se3& X_WS = model::frame_pose(rig.sim->data(), model::Frame::kRightFootFt);
    const Vec3 w_S = X_WS.R.transpose() * (load.mass * model::icub_model().gravity_W);
    const Vec3 c_S(load.p_SCom[0], load.p_SCom[1], load.p_SCom[2]);
    FtMeasurement& ft = s.foot_ft[1];
    ft.force_N = w_S + scale * (ft.force_N - w_S);
    ft.torque_Nm = c_S.cross(w_S) + scale * (ft.torque_Nm - c_S.cross(w_S));
    s.joint_position_rad[knee] += knee_offset;
  };
  std::array<int, 2> switches{};
  std::array<bool, 2> contact = {rig.state().feet[0].in_contact, rig.state().feet[1].in_contact};
  ASSERT_TRUE(contact[0] && contact[1]);
  Vec3 p_last = rig.state().q.head<3>();
  Vec3 left_anchor = rig.state().feet[0].anchor_W;
  double max_step = 0.0, max_err = 0.0, left_reanchor = 0.0, off_force = 0.0, on_force = 0.0;
  const Vec3 err0 = rig.state().q.head<3>() - truth_of(*rig.sim).p_WB;
  const int n = static_cast<int>(std::lround(1.3 * kProfile / kDt));
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt / kProfile;  // profile time
    knee_offset = 0.5 * kDeg * std::clamp((t - 0.1) / 0.3, 0.0, 1.0);
    scale = t < 0.4   ? 1.0
            : t < 0.6 ? 1.0 - (t - 0.4) / 0.2
            : t < 0.9 ? 0.0
            : t < 1.1 ? (t - 0.9) / 0.2
                      : 1.0;
    rig.tick();
    const EstimatedState& s = rig.state();
    ASSERT_TRUE(all_finite(s));
    for (int f = 0; f < 2; ++f) {
      if (s.feet[f].in_contact != contact[f]) {
        ++switches[f];
        contact[f] = s.feet[f].in_contact;
        if (f == 1 && !contact[f]) {
          off_force = s.feet[f].normal_force_N;
          left_reanchor = (s.feet[0].anchor_W - left_anchor).norm();
        }
        if (f == 1 && contact[f]) on_force = s.feet[f].normal_force_N;
      }
    }
    left_anchor = s.feet[0].anchor_W;
    max_step = std::max(max_step, (s.q.head<3>() - p_last).norm());
    p_last = s.q.head<3>();
    max_err = std::max(max_err, (s.q.head<3>() - truth_of(*rig.sim).p_WB - err0).norm());
  }
  std::printf(
      "lift-off/touchdown: switches left %d right %d (off at %.2f N, on at %.2f N); "
      "left foot re-anchored by %.3f mm at lift-off; max base step %.4f mm/tick; base "
      "drift from truth %.3f mm\n",
      switches[0], switches[1], off_force, on_force, 1e3 * left_reanchor, 1e3 * max_step,
      1e3 * max_err);
  EXPECT_EQ(switches[0], 0);
  EXPECT_EQ(switches[1], 2);  // off once, on once: no chatter
  EXPECT_TRUE(contact[1]);
  EXPECT_LT(off_force, rig.est->config().contact_off_N);
  EXPECT_GT(on_force, rig.est->config().contact_on_N);
  // The left foot stays primary (it carries more from the start of the unloading on): its anchor
  // holds through the right foot's lift-off and touchdown, and the right knee's 0.5 deg error
  // does not reach the base.
  EXPECT_EQ(left_reanchor, 0.0);
  EXPECT_LT(max_step, 0.5e-3);
  EXPECT_LT(max_err, 1e-3);
}

// --- 4. faults
// --------------------------------------------------------------------------------------

TEST(Estimator, InvalidInputsRaiseTheirFaultAndKeepTheLastGoodValue) {
  Rig rig;
  rig.run_until_ready();
  for (int k = 0; k < 50; ++k) rig.tick();
  const int j = model::joint_index("l_knee");
  struct Case {
    const char* what;
    std::function<void(SensorState&)> edit;
    std::uint32_t faults;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"NaN joint position", [&](SensorState& s) { s.joint_position_rad[j] = nan; },
       kFaultInvalidJoint},
      {"NaN joint velocity", [&](SensorState& s) { s.joint_velocity_radps[j] = nan; },
       kFaultInvalidJoint},
      {"joint beyond its limit",
       [&](SensorState& s) { s.joint_position_rad[j] = model::icub_model().q_upper_rad[j] + 0.2; },
       kFaultInvalidJoint},
      {"joint speed out of range", [&](SensorState& s) { s.joint_velocity_radps[j] = 1e3; },
       kFaultInvalidJoint},
      {"joint flagged invalid",
       [&](SensorState& s) {
         s.joint_status[j].valid = false;
         s.joint_position_rad[j] = -1.0;
       },
       kFaultInvalidJoint},
      {"NaN F/T force", [](SensorState& s) { s.foot_ft[0].force_N.x() = std::nan(""); },
       kFaultInvalidFt},
      {"infinite F/T torque",
       [](SensorState& s) { s.foot_ft[1].torque_Nm.y() = std::numeric_limits<double>::infinity(); },
       kFaultInvalidFt},
      {"F/T flagged invalid",
       [](SensorState& s) {
         s.foot_ft[0].status.valid = false;
         s.foot_ft[0].force_N.setZero();
       },
       kFaultInvalidFt},
      {"NaN quaternion", [](SensorState& s) { s.imu.orientation_xyzw[2] = std::nan(""); },
       kFaultInvalidImu},
      {"non-unit quaternion", [](SensorState& s) { s.imu.orientation_xyzw *= 1.5; },
       kFaultInvalidImu},
      {"zero quaternion", [](SensorState& s) { s.imu.orientation_xyzw.setZero(); },
       kFaultInvalidImu},
      {"NaN gyro", [](SensorState& s) { s.imu.angular_velocity_radps.z() = std::nan(""); },
       kFaultInvalidImu},
      {"IMU flagged invalid",
       [](SensorState& s) {
         s.imu.status.valid = false;
         s.imu.orientation_xyzw << 1.0, 0.0, 0.0, 0.0;
       },
       kFaultInvalidImu},
      {"stale IMU", [](SensorState& s) { s.imu.status.age_s = 0.05; }, kFaultStaleSensor},
      {"stale joint", [&](SensorState& s) { s.joint_status[j].age_s = 0.05; }, kFaultStaleSensor},
      {"stale F/T", [](SensorState& s) { s.foot_ft[1].status.age_s = 1.0; }, kFaultStaleSensor},
      {"NaN age", [](SensorState& s) { s.foot_ft[1].status.age_s = std::nan(""); },
       kFaultStaleSensor},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const EstimatedState before = rig.state();
    rig.edit_input = c.edit;
    for (int k = 0; k < 5; ++k) {
      rig.tick();
      const EstimatedState& s = rig.state();
      EXPECT_EQ(s.faults, c.faults);
      ASSERT_TRUE(all_finite(s));
      EXPECT_TRUE(s.ready);
      if (c.faults == kFaultInvalidJoint) {
        EXPECT_EQ(s.q[7 + j], before.q[7 + j]) << "last good position";
        EXPECT_NEAR(s.v[6 + j], before.v[6 + j], 0.01);
      }
      if (c.faults == kFaultInvalidFt) {
        for (int f = 0; f < 2; ++f) {
          EXPECT_NEAR(s.feet[f].normal_force_N, before.feet[f].normal_force_N, 3.0);
          EXPECT_TRUE(s.feet[f].in_contact);
        }
      }
      EXPECT_LT(rotation_angle(base_rotation(s.q), base_rotation(before.q)), 1e-3);
      EXPECT_LT((s.q.head<3>() - before.q.head<3>()).norm(), 1e-3);
    }
    rig.edit_input = nullptr;
    rig.tick();
    EXPECT_EQ(rig.state().faults, 0u) << "faults are this tick's, not sticky";
  }
}

// Before the first good IMU sample nothing is ready and the outputs stay finite; the bias window
// counts good samples only.
TEST(Estimator, NotReadyUntilTheWindowOfGoodImuSamples) {
  Rig rig;
  rig.edit_input = [](SensorState& s) { s.imu.orientation_xyzw.setConstant(std::nan("")); };
  for (int k = 0; k < 50; ++k) {
    rig.tick();
    EXPECT_FALSE(rig.state().ready);
    EXPECT_EQ(rig.state().faults, kFaultInvalidImu);
    ASSERT_TRUE(all_finite(rig.state()));
  }
  rig.edit_input = nullptr;
  for (int k = 1; k < 200; ++k) {
    rig.tick();
    ASSERT_FALSE(rig.state().ready) << k;
  }
  rig.tick();
  EXPECT_TRUE(rig.state().ready);
  EXPECT_LT((rig.state().q.head<3>() - truth_of(*rig.sim).p_WB).norm(), 1e-3);
}

// --- 5. no heap
// -------------------------------------------------------------------------------------

TEST(Estimator, UpdateDoesNotAllocate) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "sanitised build: ASan owns malloc";
  Rig rig;
  std::size_t allocations = 0;
  for (int k = 0; k < 2000; ++k) {
    rig.sim->set_torque_command(rig.hold->update(rig.sim->state().q, rig.sim->state().v));
    rig.sim->step();
    rig.sensors->sample(*rig.sim, rig.readings);
    testing::to_sensor_state(rig.readings, rig.sim->state().time_s, rig.input);
    if (k == 1000) rig.input.foot_ft[0].force_N.x() = std::nan("");  // a fault path too
    const testing::EigenMallocForbidden no_eigen_malloc;
    {
      const testing::AllocationGuard guard;
      rig.est->update(rig.input, *rig.data);
      allocations += guard.count();
    }
  }
  EXPECT_TRUE(rig.state().ready);
  EXPECT_EQ(allocations, 0u);
}

// --- 6. configuration
// -------------------------------------------------------------------------------

TEST(Estimator, InvalidConfigNamesTheField) {
  struct Case {
    const char* field;
    std::function<void(EstimatorConfig&)> edit;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"period_s", [](EstimatorConfig& c) { c.period_s = 0.0; }},
      {"period_s", [&](EstimatorConfig& c) { c.period_s = nan; }},
      {"joint_velocity_cutoff_hz", [](EstimatorConfig& c) { c.joint_velocity_cutoff_hz = -1.0; }},
      {"joint_velocity_cutoff_hz", [](EstimatorConfig& c) { c.joint_velocity_cutoff_hz = 600.0; }},
      {"gyro_bias_window_s", [](EstimatorConfig& c) { c.gyro_bias_window_s = 0.0; }},
      {"orientation_time_constant_s",
       [](EstimatorConfig& c) { c.orientation_time_constant_s = 0.0; }},
      {"contact_off_N", [](EstimatorConfig& c) { c.contact_off_N = -1.0; }},
      {"contact_on_N", [](EstimatorConfig& c) { c.contact_on_N = c.contact_off_N; }},
      {"initial_heading_foot",
       [](EstimatorConfig& c) { c.initial_heading_foot = static_cast<model::Foot>(2); }},
      {"initial_xy_m", [&](EstimatorConfig& c) { c.initial_xy_m.x() = nan; }},
      {"initial_yaw_rad", [&](EstimatorConfig& c) { c.initial_yaw_rad = nan; }},
      {"max_stale_s", [](EstimatorConfig& c) { c.max_stale_s = 0.0; }},
      {"joint_limit_margin_rad", [](EstimatorConfig& c) { c.joint_limit_margin_rad = -0.1; }},
      {"max_joint_speed_radps", [](EstimatorConfig& c) { c.max_joint_speed_radps = 0.0; }},
      {"quaternion_norm_tolerance", [](EstimatorConfig& c) { c.quaternion_norm_tolerance = 0.0; }},
      {"min_com_height_m", [](EstimatorConfig& c) { c.min_com_height_m = 0.0; }},
  };
  for (const Case& c : cases) {
    EstimatorConfig config;
    c.edit(config);
    try {
      const Estimator est(model::icub_model(), config);
      ADD_FAILURE() << c.field << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("controller.estimator.") + c.field),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(Estimator(model::icub_model(), EstimatorConfig{}));
}

}  // namespace
}  // namespace icub::control
