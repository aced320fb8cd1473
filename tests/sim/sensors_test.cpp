// The simulated sensors (sim/sensors.hpp): the F/T sensors' frame and the foot weight they see,
// the IMU's specific force, both checked statically and against finite differences of the
// simulated motion; noise, bias and quantisation statistics; determinism; no heap in sample().
#include "sim/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/foot_geometry.hpp"
#include "model/postures.hpp"
#include "sim/posture_hold.hpp"
#include "sim/simulator.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::sim {
namespace {

using model::Vec3;
constexpr double kG = 9.81;

SensorConfig noiseless() {
  SensorConfig c;
  c.encoder_rad = {};
  c.joint_velocity_radps = {};
  c.joint_torque_Nm = {};
  c.ft_force_N = {};
  c.ft_torque_Nm = {};
  c.imu_orientation_rad = {};
  c.imu_gyro_radps = {};
  c.imu_accel_mps2 = {};
  return c;
}

// n controller periods of the gravity-compensated PD posture hold.
void stand(Simulator& sim, PostureHold& hold, int n) {
  for (int i = 0; i < n; ++i) {
    sim.set_torque_command(hold.update(sim.state().q, sim.state().v));
    sim.step();
  }
}

// The robot standing with the hold for 1999 periods from reset_standing (simulated once per
// process; tests copy it: the hold keeps no state between updates).
const Simulator& settled_standing() {
  static const std::unique_ptr<Simulator> sim = [] {
    auto s = std::make_unique<Simulator>(model::icub_model(), SimConfig{});
    s->reset_standing(model::home_posture_rad());
    PostureHold hold(model::icub_model(), model::home_posture_rad());
    stand(*s, hold, 1999);
    return s;
  }();
  return *sim;
}

// A robot in the air (no contact), tumbling with base and joint velocities, no torques.
void start_tumbling(Simulator& sim, double joint_speed_radps) {
  model::ConfigVector q = model::neutral_configuration();
  q.tail<model::kNumJoints>() = model::home_posture_rad();
  q[2] = 1.0;
  model::VelocityVector v = model::VelocityVector::Zero();
  v.head<3>() << 0.1, -0.05, 0.5;
  v.segment<3>(3) << 0.5, -0.3, 0.2;
  for (int j = 0; j < model::kNumJoints; ++j)
    v[6 + j] = joint_speed_radps * std::sin(1.7 * j + 0.3);
  sim.reset(q, v);
  sim.set_torque_command(model::JointVector::Zero());
}

// Sensor frame S of foot f in world.
model::Se3 sensor_pose_W(const Simulator& sim, const SensorModel& sensors, int f) {
  const auto& g = sensors.foot_ft_geometry(static_cast<model::Foot>(f));
  return sim.data().X_WB[g.body] * g.X_AS;
}

// Sum of foot f's contact forces (world) and their moment about o_W.
model::Force contact_wrench_W(const Simulator& sim, int f, const Vec3& o_W) {
  model::Force w;
  const model::Frame sole = model::sole_frame(static_cast<model::Foot>(f));
  const model::Se3& X_WSole = sim.data().X_WF[model::index(sole)];
  for (int k = 4 * f; k < 4 * f + 4; ++k) {
    const ContactPoint& c = sim.state().contacts[k];
    if (!c.in_contact) continue;
    const Vec3 p_W = X_WSole.act(Simulator::contact_corner(k));
    w.f += c.force_W;
    w.n += (p_W - o_W).cross(c.force_W);
  }
  return w;
}

bool same_bits(const double* a, const double* b, int n) {
  return std::memcmp(a, b, sizeof(double) * static_cast<std::size_t>(n)) == 0;
}
bool same_bits(const SensorReadings& a, const SensorReadings& b) {
  bool same =
      same_bits(a.joint_position_rad.data(), b.joint_position_rad.data(), model::kNumJoints) &&
      same_bits(a.joint_velocity_radps.data(), b.joint_velocity_radps.data(), model::kNumJoints) &&
      same_bits(a.joint_torque_Nm.data(), b.joint_torque_Nm.data(), model::kNumJoints) &&
      same_bits(a.imu.orientation_xyzw.data(), b.imu.orientation_xyzw.data(), 4) &&
      same_bits(a.imu.angular_velocity_radps.data(), b.imu.angular_velocity_radps.data(), 3) &&
      same_bits(a.imu.linear_acceleration_mps2.data(), b.imu.linear_acceleration_mps2.data(), 3);
  for (int f = 0; f < 2; ++f) {
    same = same && same_bits(a.foot_ft[f].force_N.data(), b.foot_ft[f].force_N.data(), 3) &&
           same_bits(a.foot_ft[f].torque_Nm.data(), b.foot_ft[f].torque_Nm.data(), 3);
  }
  return same;
}

model::Mat3 rotation_xyzw(const Eigen::Vector4d& q) {
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
}

// Rotation vector of R.
Vec3 log_so3(const model::Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// --- geometry ---------------------------------------------------------------------------------

TEST(SensorModel, FootSensorFrameAndLoadMatchTheModel) {
  const model::Model& m = model::icub_model();
  const SensorModel sensors(m, noiseless());
  const model::Frame ft_frames[2] = {model::Frame::kLeftFootFt, model::Frame::kRightFootFt};
  for (int f = 0; f < 2; ++f) {
    const auto& g = sensors.foot_ft_geometry(static_cast<model::Foot>(f));
    // The generated sensor frame is the model's l_foot_ft / r_foot_ft frame.
    const model::Se3& X_AF = m.X_AF[model::index(ft_frames[f])];
    EXPECT_EQ(g.body, m.frame_body[model::index(ft_frames[f])]);
    EXPECT_LT((g.X_AS.R - X_AF.R).norm(), 1e-12);
    EXPECT_LT((g.X_AS.p - X_AF.p).norm(), 1e-12);
    // The sole turned 180 deg about x; origin (-0.0035, 0, 0.004) in the sole frame.
    const model::Se3 X_SoleS = m.X_AF[g.sole_frame].inverse() * g.X_AS;
    EXPECT_LT((X_SoleS.R - Vec3(1.0, -1.0, -1.0).asDiagonal().toDenseMatrix()).norm(), 1e-12);
    EXPECT_LT((X_SoleS.p - Vec3(-0.0035, 0.0, 0.004)).norm(), 1e-12);
    // The load is the foot link, 0.383 kg, its CoM in front of the sensor, between the contact
    // plane and the ankle axes.
    EXPECT_NEAR(g.load_A.m, 0.383, 0.001);
    const Vec3 c_Sole = m.X_AF[g.sole_frame].inverse().act(g.load_A.com());
    EXPECT_GT(c_Sole.x(), 0.0);
    EXPECT_GT(c_Sole.z(), -model::kSoleAboveContactPlane_m);
    EXPECT_LT(c_Sole.z(), 0.0645);  // below the ankle axes
  }
}

// --- the simulator's data contract that the F/T and IMU models rely on -------------------------

// data().a is ABA's gravity-shifted acceleration a' = a - (R_WA^T g, 0) of the last sub-step, with
// data().v its velocity: for a leaf body (the foot), the joint's torque is the z moment of
// I a' + v x* I v - f_ext, exactly as the simulator applied it.
TEST(SensorModel, SimulatorDataHoldsGravityShiftedAccelerations) {
  const model::Model& m = model::icub_model();
  SimConfig cfg;
  cfg.joints.actuator_time_constant_s = 0.0;  // the applied torque is the command
  Simulator sim(m, cfg);
  sim.reset_standing(model::home_posture_rad());
  PostureHold hold(m, model::home_posture_rad());
  stand(sim, hold, 150);  // still moving: accelerations, velocities and contact forces all matter
  const SensorModel sensors(m, noiseless());
  const model::Data& d = sim.data();
  for (int f = 0; f < 2; ++f) {
    const int b = sensors.foot_ft_geometry(static_cast<model::Foot>(f)).body;
    const int j = b - 1;
    const model::Inertia& I = sim.model().inertia[b];
    const model::Force f_ext = d.X_WB[b].act_inv(sim.external_forces()[b]);
    const model::Force w =
        I * d.a[b] + model::cross(d.v[b], I * d.v[b]) + model::Force{-f_ext.f, -f_ext.n};
    const double tau = sim.state().tau_actuator_Nm[j] + sim.state().tau_friction_Nm[j];
    EXPECT_NEAR(w.n.z(), tau, 1e-9) << "joint " << model::kJointNames[j];
    // With the true acceleration (gravity added back) the balance fails: the test can tell.
    model::Motion a_true = d.a[b];
    a_true.v += d.X_WB[b].R.transpose() * sim.model().gravity_W;
    const model::Force w_true =
        I * a_true + model::cross(d.v[b], I * d.v[b]) + model::Force{-f_ext.f, -f_ext.n};
    EXPECT_GT(std::abs(w_true.n.z() - tau), 1e-3);
    std::printf("foot %d: joint torque %.6f N m, balance error %.2e (with true a: %.2e)\n", f, tau,
                w.n.z() - tau, w_true.n.z() - tau);
  }
}

// --- F/T -----------------------------------------------------------------------------------------

// Standing still: the sensor sees the foot's contact forces minus the foot's own weight, in a
// frame whose z points down.
TEST(SensorModel, StandingFootFtSeesContactMinusFootWeight) {
  const model::Model& m = model::icub_model();
  Simulator sim = settled_standing();
  PostureHold hold(m, model::home_posture_rad());
  stand(sim, hold, 1);  // 2 s
  SensorModel sensors(m, noiseless());
  SensorReadings r;
  sensors.sample(sim, r);
  SensorConfig opposite = noiseless();
  opposite.ft_measure_direction = FtMeasureDirection::kParentToChild;
  SensorModel sensors_p2c(m, opposite);
  SensorReadings r_p2c;
  sensors_p2c.sample(sim, r_p2c);

  const Vec3 g_W = m.gravity_W;
  double total_z = 0.0;
  for (int f = 0; f < 2; ++f) {
    const auto& g = sensors.foot_ft_geometry(static_cast<model::Foot>(f));
    const model::Se3 X_WS = sensor_pose_W(sim, sensors, f);
    const model::Force c = contact_wrench_W(sim, f, X_WS.p);
    const Vec3 c_W = sim.data().X_WB[g.body].act(g.load_A.com());
    // Static balance of the load: reading (child on parent) = contacts + load weight.
    const Vec3 f_expected = c.f + g.load_A.m * g_W;
    const Vec3 n_expected = c.n + (c_W - X_WS.p).cross(g.load_A.m * g_W);
    const Vec3 f_got = X_WS.R * r.foot_ft[f].force_N;
    const Vec3 n_got = X_WS.R * r.foot_ft[f].torque_Nm;
    const double f_err = (f_got - f_expected).norm() / f_expected.norm();
    const double n_err = (n_got - n_expected).norm() / (0.1 * f_expected.norm());
    EXPECT_LT(f_err, 1e-6);
    EXPECT_LT(n_err, 1e-6);
    // Foot flat: the sensor's z is world down, so the force z is minus the vertical load.
    const double tilt = std::acos(std::clamp(-X_WS.R.col(2).z(), -1.0, 1.0));
    EXPECT_LT(tilt,
              5e-3);  // the compliant contact tilts it by about 2 mrad (CoP behind the centre)
    EXPECT_LT(r.foot_ft[f].force_N.z(), 0.0);
    const double weight = g.load_A.m * kG;
    EXPECT_NEAR(-r.foot_ft[f].force_N.z(), c.f.z() - weight, 1e-3 * c.f.norm());
    // Without the foot's weight the check fails by m_foot g: the test can tell.
    EXPECT_GT((f_got - c.f).norm() / f_expected.norm(), 1e3 * 1e-6);
    // The opposite direction is the exact negative.
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(r_p2c.foot_ft[f].force_N[i], -r.foot_ft[f].force_N[i]);
      EXPECT_EQ(r_p2c.foot_ft[f].torque_Nm[i], -r.foot_ft[f].torque_Nm[i]);
    }
    total_z += c.f.z();
    std::printf(
        "foot %d: contact force (%.4f, %.4f, %.4f) N, F/T force (%.4f, %.4f, %.4f) N, "
        "torque (%.5f, %.5f, %.5f) N m (sensor frame), foot weight %.4f N, |F/T| - "
        "(|contact| - m g) = %.2e N, balance error %.2e (force), %.2e (moment), tilt %.2e rad\n",
        f, c.f.x(), c.f.y(), c.f.z(), r.foot_ft[f].force_N.x(), r.foot_ft[f].force_N.y(),
        r.foot_ft[f].force_N.z(), r.foot_ft[f].torque_Nm.x(), r.foot_ft[f].torque_Nm.y(),
        r.foot_ft[f].torque_Nm.z(), weight, r.foot_ft[f].force_N.norm() - (c.f.norm() - weight),
        f_err, n_err, tilt);
  }
  std::printf("sum of contact z %.4f N, m g %.4f N\n", total_z, m.total_mass_kg * kG);
}

// In free fall nothing presses on anything: the F/T sensors and the accelerometer read zero.
TEST(SensorModel, FreeFallReadsZero) {
  const model::Model& m = model::icub_model();
  SimConfig cfg;
  cfg.contact_enabled = false;
  Simulator sim(m, cfg);
  model::ConfigVector q = model::neutral_configuration();
  q.tail<model::kNumJoints>() = model::home_posture_rad();
  q[2] = 2.0;
  sim.reset(q, model::VelocityVector::Zero());
  sim.set_torque_command(model::JointVector::Zero());
  SensorModel sensors(m, noiseless());
  SensorReadings r;
  double max_f = 0.0, max_n = 0.0, max_acc = 0.0, max_gyro = 0.0;
  for (int i = 0; i < 200; ++i) {
    sim.step();
    sensors.sample(sim, r);
    for (int f = 0; f < 2; ++f) {
      max_f = std::max(max_f, r.foot_ft[f].force_N.norm());
      max_n = std::max(max_n, r.foot_ft[f].torque_Nm.norm());
    }
    max_acc = std::max(max_acc, r.imu.linear_acceleration_mps2.norm());
    max_gyro = std::max(max_gyro, r.imu.angular_velocity_radps.norm());
  }
  EXPECT_NEAR(sim.state().v[2], -kG * sim.state().time_s, 1e-9);  // it is falling
  EXPECT_LT(max_f, 1e-9);
  EXPECT_LT(max_n, 1e-9);
  EXPECT_LT(max_acc, 1e-9);
  EXPECT_LT(max_gyro, 1e-9);
  std::printf(
      "free fall 0.2 s: max |F/T force| %.2e N, |torque| %.2e N m, |accel| %.2e m/s^2, "
      "|gyro| %.2e rad/s\n",
      max_f, max_n, max_acc, max_gyro);
}

// Errors of the noise-free readings of a robot tumbling in the air (joints swinging, no contact,
// gravity on) for 10 ms, against finite differences of the simulated motion with physics step dt:
// the F/T reading against the wrench that the load's momentum rate and weight require, the IMU
// against the second difference of imu_frame's origin (minus g) and the rotation increments.
struct MovingErrors {
  double f = 0.0, n = 0.0, acc = 0.0, gyro = 0.0;                          // max |error|
  double scale_f = 0.0, scale_n = 0.0, scale_acc = 0.0, scale_gyro = 0.0;  // max |reading|
  double velocity_product = 0.0;  // max |v x* I_L v| (force part): what a wrong sign would cost
};

MovingErrors moving_errors(double dt) {
  const model::Model& m = model::icub_model();
  SimConfig cfg;
  cfg.contact_enabled = false;
  cfg.period_s = dt;
  cfg.substeps = 1;
  Simulator sim(m, cfg);
  start_tumbling(sim, 4.0);
  SensorModel sensors(m, noiseless());
  SensorReadings r;

  const int n_steps = static_cast<int>(std::lround(0.01 / dt));
  struct Sample {
    FtReading ft[2];
    model::Force h_W[2];  // load momentum, world, about the world origin
    Vec3 c_W[2];          // load CoM
    model::Se3 X_WS[2];
    double vp[2] = {0.0, 0.0};
    ImuReading imu;
    model::Se3 X_WI;
  };
  std::vector<Sample> s(static_cast<std::size_t>(n_steps));
  for (Sample& x : s) {
    sim.step();  // data(): the state before this step's integration
    sensors.sample(sim, r);
    const model::Data& d = sim.data();
    for (int f = 0; f < 2; ++f) {
      const auto& g = sensors.foot_ft_geometry(static_cast<model::Foot>(f));
      x.ft[f] = sensors.truth().foot_ft[f];
      x.h_W[f] = d.X_WB[g.body].act(g.load_A * d.v[g.body]);
      x.c_W[f] = d.X_WB[g.body].act(g.load_A.com());
      x.X_WS[f] = d.X_WB[g.body] * g.X_AS;
      x.vp[f] = model::cross(d.v[g.body], g.load_A * d.v[g.body]).f.norm();
    }
    x.imu = sensors.truth().imu;
    x.X_WI = d.X_WF[model::index(model::Frame::kImu)];
  }

  const Vec3 g_W = m.gravity_W;
  MovingErrors e;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    for (int f = 0; f < 2; ++f) {
      const auto& g = sensors.foot_ft_geometry(static_cast<model::Foot>(f));
      const model::Force& hp = s[k + 1].h_W[f];
      const model::Force& hm = s[k - 1].h_W[f];
      const Vec3 weight = g.load_A.m * g_W;
      // Upper part on the load = momentum rate - weight; the reading is its opposite.
      const model::Force upper_W{(hp.f - hm.f) / (2 * dt) - weight,
                                 (hp.n - hm.n) / (2 * dt) - s[k].c_W[f].cross(weight)};
      const model::Force expected = s[k].X_WS[f].act_inv(model::Force{-upper_W.f, -upper_W.n});
      e.f = std::max(e.f, (expected.f - s[k].ft[f].force_N).norm());
      e.n = std::max(e.n, (expected.n - s[k].ft[f].torque_Nm).norm());
      e.scale_f = std::max(e.scale_f, s[k].ft[f].force_N.norm());
      e.scale_n = std::max(e.scale_n, s[k].ft[f].torque_Nm.norm());
      e.velocity_product = std::max(e.velocity_product, s[k].vp[f]);
    }
    const model::Se3& X = s[k].X_WI;
    const Vec3 a_W = (s[k + 1].X_WI.p - 2.0 * X.p + s[k - 1].X_WI.p) / (dt * dt);
    const Vec3 acc_I = X.R.transpose() * (a_W - g_W);
    const Vec3 gyro_I = log_so3(s[k - 1].X_WI.R.transpose() * s[k + 1].X_WI.R) / (2 * dt);
    e.acc = std::max(e.acc, (acc_I - s[k].imu.linear_acceleration_mps2).norm());
    e.gyro = std::max(e.gyro, (gyro_I - s[k].imu.angular_velocity_radps).norm());
    e.scale_acc = std::max(e.scale_acc, s[k].imu.linear_acceleration_mps2.norm());
    e.scale_gyro = std::max(e.scale_gyro, s[k].imu.angular_velocity_radps.norm());
  }
  return e;
}

// The finite-difference errors are first order in dt (semi-implicit Euler): they halve when the
// step halves, so the readings agree with the motion in the limit. A wrong term in the models
// (a velocity-product sign, gravity, a frame) leaves an error that does not shrink with dt.
TEST(SensorModel, MovingReadingsConvergeToFiniteDifferences) {
  const double dts[3] = {1e-4, 5e-5, 2.5e-5};
  MovingErrors e[3];
  for (int i = 0; i < 3; ++i) {
    e[i] = moving_errors(dts[i]);
    std::printf(
        "dt %.1e s: F/T force error %.2e of %.3f N (velocity-product term up to %.3f N), "
        "torque %.2e of %.4f N m; IMU accel %.2e of %.3f m/s^2, gyro %.2e of %.3f rad/s\n",
        dts[i], e[i].f, e[i].scale_f, e[i].velocity_product, e[i].n, e[i].scale_n, e[i].acc,
        e[i].scale_acc, e[i].gyro, e[i].scale_gyro);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(e[i].f / e[i + 1].f, 1.8) << "dt " << dts[i];
    EXPECT_GT(e[i].n / e[i + 1].n, 1.8) << "dt " << dts[i];
    EXPECT_GT(e[i].acc / e[i + 1].acc, 1.8) << "dt " << dts[i];
    EXPECT_GT(e[i].gyro / e[i + 1].gyro, 1.8) << "dt " << dts[i];
  }
  const MovingErrors& fine = e[2];
  EXPECT_LT(fine.f, 2e-3 * fine.scale_f);
  EXPECT_LT(fine.n, 3e-3 * fine.scale_n);
  EXPECT_LT(fine.acc, 1e-3 * fine.scale_acc);
  EXPECT_LT(fine.gyro, 1e-3 * fine.scale_gyro);
  // The motion is violent enough that a wrong velocity-product term would show.
  EXPECT_GT(fine.velocity_product, 100.0 * fine.f);
  EXPECT_GT(fine.scale_acc, 1.0);
}

// A perturbed plant: the load below the sensor keeps its share of the foot body's mass.
TEST(SensorModel, PerturbedFootMassScalesTheLoad) {
  model::Model plant = model::icub_model();
  const SensorModel nominal_sensors(model::icub_model(), noiseless());
  constexpr double kScale = 1.3;
  for (int f = 0; f < 2; ++f) {
    model::Inertia& I =
        plant.inertia[nominal_sensors.foot_ft_geometry(static_cast<model::Foot>(f)).body];
    I.m *= kScale;
    I.h *= kScale;
    I.I *= kScale;
  }
  Simulator sim(plant, SimConfig{});
  sim.reset_standing(model::home_posture_rad());
  PostureHold hold(plant, model::home_posture_rad());
  stand(sim, hold, 1000);
  SensorModel sensors(plant, noiseless());
  SensorReadings r;
  sensors.sample(sim, r);
  for (int f = 0; f < 2; ++f) {
    const auto& g = sensors.foot_ft_geometry(static_cast<model::Foot>(f));
    const auto& g0 = nominal_sensors.foot_ft_geometry(static_cast<model::Foot>(f));
    EXPECT_NEAR(g.load_A.m, kScale * g0.load_A.m, 1e-12);
    EXPECT_LT((g.load_A.com() - g0.load_A.com()).norm(), 1e-12);
    const model::Se3 X_WS = sensor_pose_W(sim, sensors, f);
    const model::Force c = contact_wrench_W(sim, f, X_WS.p);
    const Vec3 f_expected = c.f + g.load_A.m * plant.gravity_W;
    const Vec3 f_got = X_WS.R * r.foot_ft[f].force_N;
    EXPECT_LT((f_got - f_expected).norm() / f_expected.norm(), 1e-6);
  }
}

// --- IMU
// -------------------------------------------------------------------------------------------

// Standing, the accelerometer reads +g along world up, in the IMU frame. The PD hold leaves a
// lightly damped sway (about 1e-2 m/s^2 at the head after 2 s), so the reading is compared both
// with R_WI^T (0, 0, g) to the sway's size and, exactly, with the finite-difference acceleration.
TEST(SensorModel, StandingImuReadsGravityUp) {
  const model::Model& m = model::icub_model();
  Simulator sim = settled_standing();
  PostureHold hold(m, model::home_posture_rad());
  SensorReadings r;
  SensorModel sensors(m, noiseless());
  const int imu = model::index(model::Frame::kImu);
  const model::Se3 X0 = sim.data().X_WF[imu];
  stand(sim, hold, 1);
  sensors.sample(sim, r);
  const model::Se3 X1 = sim.data().X_WF[imu];
  stand(sim, hold, 1);
  const model::Se3 X2 = sim.data().X_WF[imu];
  const double T = sim.config().period_s;

  const model::Mat3& R_WI = X1.R;
  const Vec3 still = R_WI.transpose() * Vec3(0.0, 0.0, kG);
  const Vec3 a_W = (X2.p - 2.0 * X1.p + X0.p) / (T * T);
  const Vec3 moving = R_WI.transpose() * (a_W - m.gravity_W);
  const Vec3 gyro = log_so3(X0.R.transpose() * X2.R) / (2.0 * T);
  const double still_err = (r.imu.linear_acceleration_mps2 - still).norm();
  const double acc_err = (r.imu.linear_acceleration_mps2 - moving).norm();
  const double gyro_err = (r.imu.angular_velocity_radps - gyro).norm();
  EXPECT_LT(still_err, 0.05);
  EXPECT_LT(acc_err, 1e-4);
  EXPECT_LT(r.imu.angular_velocity_radps.norm(), 0.01);
  EXPECT_LT(gyro_err, 1e-5);
  EXPECT_NEAR(r.imu.orientation_xyzw.norm(), 1.0, 1e-15);
  EXPECT_GE(r.imu.orientation_xyzw[3], 0.0);
  EXPECT_LT(log_so3(R_WI.transpose() * rotation_xyzw(r.imu.orientation_xyzw)).norm(), 1e-12);

  // Its own heading: the orientation turns about world z; rates and specific force do not.
  SensorConfig turned = noiseless();
  turned.imu_heading_rad = 0.7;
  SensorModel sensors_turned(m, turned);
  SensorReadings rt;
  sensors_turned.sample(sim, rt);
  sensors.sample(sim, r);
  const model::Mat3 R_EI =
      Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix() * sim.data().X_WF[imu].R;
  EXPECT_LT(log_so3(R_EI.transpose() * rotation_xyzw(rt.imu.orientation_xyzw)).norm(), 1e-12);
  EXPECT_EQ(rt.imu.linear_acceleration_mps2, r.imu.linear_acceleration_mps2);
  EXPECT_EQ(rt.imu.angular_velocity_radps, r.imu.angular_velocity_radps);
  std::printf(
      "standing IMU at 2 s: accel (%.6f, %.6f, %.6f) m/s^2; - R_WI^T (0, 0, g): %.2e; - "
      "finite-difference a - g: %.2e; |gyro| %.2e rad/s, - finite difference: %.2e\n",
      r.imu.linear_acceleration_mps2.x(), r.imu.linear_acceleration_mps2.y(),
      r.imu.linear_acceleration_mps2.z(), still_err, acc_err, r.imu.angular_velocity_radps.norm(),
      gyro_err);
}

// --- noise, bias, quantisation
// ---------------------------------------------------------------------

TEST(SensorModel, NoiseAndBiasStatisticsMatchSettings) {
  const model::Model& m = model::icub_model();
  Simulator sim(m, SimConfig{});
  sim.reset_standing(model::home_posture_rad());
  PostureHold hold(m, model::home_posture_rad());
  stand(sim, hold, 10);
  SensorConfig c = noiseless();
  c.seed = 7;
  c.encoder_rad = {1e-3, 2e-4, 0.0};
  c.joint_velocity_radps = {0.01, -0.003, 0.0};
  c.joint_torque_Nm = {0.05, 0.02, 0.0};
  c.ft_force_N = {0.5, 0.3, 0.0};
  c.ft_torque_Nm = {0.02, -0.01, 0.0};
  c.imu_orientation_rad = {0.001, 0.0005, 0.0};
  c.imu_gyro_radps = {0.002, 0.001, 0.0};
  c.imu_accel_mps2 = {0.02, -0.05, 0.0};
  SensorModel sensors(m, c);

  // Errors (reading - truth) of every channel component, with their settings.
  struct Component {
    std::string name;
    ChannelNoise noise;
    double sum = 0.0, sum_sq = 0.0;
  };
  std::vector<Component> comps;
  const auto add = [&](const std::string& name, const ChannelNoise& n, int count) {
    for (int i = 0; i < count; ++i) comps.push_back({name + "[" + std::to_string(i) + "]", n});
  };
  add("encoder", c.encoder_rad, model::kNumJoints);
  add("velocity", c.joint_velocity_radps, model::kNumJoints);
  add("torque", c.joint_torque_Nm, model::kNumJoints);
  add("ft_force", c.ft_force_N, 6);
  add("ft_torque", c.ft_torque_Nm, 6);
  add("orientation", c.imu_orientation_rad, 3);
  add("gyro", c.imu_gyro_radps, 3);
  add("accel", c.imu_accel_mps2, 3);

  constexpr int kN = 20000;
  SensorReadings r;
  std::vector<double> e;
  for (int n = 0; n < kN; ++n) {
    sensors.sample(sim, r);  // the same state every time: the truth is fixed
    const SensorReadings& t = sensors.truth();
    e.clear();
    for (int j = 0; j < model::kNumJoints; ++j)
      e.push_back(r.joint_position_rad[j] - t.joint_position_rad[j]);
    for (int j = 0; j < model::kNumJoints; ++j)
      e.push_back(r.joint_velocity_radps[j] - t.joint_velocity_radps[j]);
    for (int j = 0; j < model::kNumJoints; ++j)
      e.push_back(r.joint_torque_Nm[j] - t.joint_torque_Nm[j]);
    for (int f = 0; f < 2; ++f)
      for (int i = 0; i < 3; ++i) e.push_back(r.foot_ft[f].force_N[i] - t.foot_ft[f].force_N[i]);
    for (int f = 0; f < 2; ++f)
      for (int i = 0; i < 3; ++i)
        e.push_back(r.foot_ft[f].torque_Nm[i] - t.foot_ft[f].torque_Nm[i]);
    const Vec3 delta = log_so3(rotation_xyzw(t.imu.orientation_xyzw).transpose() *
                               rotation_xyzw(r.imu.orientation_xyzw));
    for (int i = 0; i < 3; ++i) e.push_back(delta[i]);
    for (int i = 0; i < 3; ++i)
      e.push_back(r.imu.angular_velocity_radps[i] - t.imu.angular_velocity_radps[i]);
    for (int i = 0; i < 3; ++i)
      e.push_back(r.imu.linear_acceleration_mps2[i] - t.imu.linear_acceleration_mps2[i]);
    ASSERT_EQ(e.size(), comps.size());
    for (std::size_t i = 0; i < e.size(); ++i) {
      comps[i].sum += e[i];
      comps[i].sum_sq += e[i] * e[i];
    }
  }
  double worst_mean = 0.0, worst_std = 0.0;
  for (const Component& k : comps) {
    const double mean = k.sum / kN;
    const double std_dev = std::sqrt((k.sum_sq - kN * mean * mean) / (kN - 1));
    const double sigma = k.noise.noise_std;
    const double mean_z = std::abs(mean - k.noise.bias) / (sigma / std::sqrt(double{kN}));
    EXPECT_LT(mean_z, 4.0) << k.name << ": mean " << mean << ", bias " << k.noise.bias;
    EXPECT_NEAR(std_dev / sigma, 1.0, 0.05) << k.name;
    worst_mean = std::max(worst_mean, mean_z);
    worst_std = std::max(worst_std, std::abs(std_dev / sigma - 1.0));
  }
  std::printf(
      "%zu channel components, %d samples: worst |mean - bias| %.2f sigma/sqrt(N), worst "
      "std error %.2f%%\n",
      comps.size(), kN, worst_mean, 100.0 * worst_std);
}

TEST(SensorModel, EncodersAreQuantisedToOneIcubDegree) {
  const double quantum = 2.0 * std::numbers::pi / 65536.0;
  EXPECT_NEAR(SensorConfig{}.encoder_rad.quantum, quantum, 1e-18);
  const model::Model& m = model::icub_model();
  SimConfig cfg;
  cfg.contact_enabled = false;
  Simulator sim(m, cfg);
  start_tumbling(sim, 2.0);  // sweeps the joint angles through many quanta
  SensorConfig c = noiseless();
  c.encoder_rad = {0.0, 0.0, quantum};
  SensorModel sensors(m, c);
  SensorReadings r;
  double worst_multiple = 0.0, worst_err = 0.0;
  for (int k = 0; k < 500; ++k) {
    sim.step();
    sensors.sample(sim, r);
    for (int j = 0; j < model::kNumJoints; ++j) {
      const double ratio = r.joint_position_rad[j] / quantum;
      worst_multiple = std::max(
          worst_multiple, std::abs(ratio - std::round(ratio)) / std::max(1.0, std::abs(ratio)));
      worst_err = std::max(
          worst_err, std::abs(r.joint_position_rad[j] - sensors.truth().joint_position_rad[j]));
    }
  }
  EXPECT_LE(worst_multiple, 1e-12);
  EXPECT_LE(worst_err, 0.5 * quantum * (1.0 + 1e-12));
  EXPECT_GT(worst_err, 0.45 * quantum);  // quantisation is really on

  // With noise and bias before the quantiser: still multiples; error = bias + noise + rounding.
  const double sigma = 3.0 * quantum, bias = 0.4 * quantum;
  c.encoder_rad = {sigma, bias, quantum};
  SensorModel noisy(m, c);
  constexpr int kN = 20000;
  double sum = 0.0, sum_sq = 0.0;
  worst_multiple = 0.0;
  for (int k = 0; k < kN; ++k) {
    noisy.sample(sim, r);
    for (int j = 0; j < model::kNumJoints; ++j) {
      const double ratio = r.joint_position_rad[j] / quantum;
      worst_multiple = std::max(
          worst_multiple, std::abs(ratio - std::round(ratio)) / std::max(1.0, std::abs(ratio)));
      const double err = r.joint_position_rad[j] - noisy.truth().joint_position_rad[j];
      sum += err;
      sum_sq += err * err;
    }
  }
  const double n = double{kN} * model::kNumJoints;
  const double mean = sum / n;
  const double std_dev = std::sqrt(sum_sq / n - mean * mean);
  const double expected_std = std::sqrt(sigma * sigma + quantum * quantum / 12.0);
  EXPECT_LE(worst_multiple, 1e-12);
  EXPECT_LT(std::abs(mean - bias), 4.0 * expected_std / std::sqrt(n));
  EXPECT_NEAR(std_dev / expected_std, 1.0, 0.05);
  std::printf(
      "encoder: worst |error| %.3f quanta noise-free; with noise mean %.4f quanta (bias "
      "0.4), std %.4f quanta (expected %.4f)\n",
      worst_err / quantum, mean / quantum, std_dev / quantum, expected_std / quantum);
}

// --- determinism
// -----------------------------------------------------------------------------------

TEST(SensorModel, SameSeedSameBitsOtherSeedOtherBits) {
  const model::Model& m = model::icub_model();
  Simulator sim(m, SimConfig{});
  sim.reset_standing(model::home_posture_rad());
  PostureHold hold(m, model::home_posture_rad());
  SensorConfig c;  // the default noise
  c.seed = 42;
  SensorModel a(m, c), b(m, c);
  c.seed = 43;
  SensorModel other(m, c);
  SensorReadings ra, rb, ro;
  int same = 0, differ = 0;
  for (int k = 0; k < 1000; ++k) {
    stand(sim, hold, 1);
    a.sample(sim, ra);
    b.sample(sim, rb);
    other.sample(sim, ro);
    same += same_bits(ra, rb) ? 1 : 0;
    differ += same_bits(ra, ro) ? 0 : 1;
  }
  EXPECT_EQ(same, 1000);
  EXPECT_EQ(differ, 1000);
}

TEST(SensorModel, PerAxisFtOffsetsAddToTheReadings) {
  // Same seed, same noise draws: the readings differ by the offsets exactly (up to rounding).
  const model::Model& m = model::icub_model();
  Simulator sim(m, SimConfig{});
  sim.reset_standing(model::home_posture_rad());
  PostureHold hold(m, model::home_posture_rad());
  SensorConfig c;
  SensorModel plain(m, c);
  c.ft_force_offset_N = {{{1.5, -2.0, 7.0}, {-3.0, 0.5, -4.5}}};
  c.ft_torque_offset_Nm = {{{0.1, -0.2, 0.03}, {0.05, 0.4, -0.15}}};
  SensorModel offset(m, c);
  SensorReadings a, b;
  stand(sim, hold, 10);
  plain.sample(sim, a);
  offset.sample(sim, b);
  for (int f = 0; f < 2; ++f) {
    const auto u = static_cast<std::size_t>(f);
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_NEAR(b.foot_ft[u].force_N[i] - a.foot_ft[u].force_N[i], c.ft_force_offset_N[u][k],
                  1e-9);
      EXPECT_NEAR(b.foot_ft[u].torque_Nm[i] - a.foot_ft[u].torque_Nm[i],
                  c.ft_torque_offset_Nm[u][k], 1e-9);
    }
  }
  EXPECT_EQ(a.joint_torque_Nm, b.joint_torque_Nm) << "nothing else changes";
  c.ft_torque_offset_Nm[1][2] = std::nan("");
  try {
    const SensorModel bad(m, c);
    FAIL() << "a NaN offset accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SensorConfig.ft_torque_offset_Nm"), std::string::npos)
        << e.what();
  }
}

// --- real-time
// ---------------------------------------------------------------------------------------

TEST(SensorModel, SampleDoesNotAllocate) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "sanitised build: ASan owns malloc";
  const model::Model& m = model::icub_model();
  auto sim = std::make_unique<Simulator>(m, SimConfig{});
  sim->reset_standing(model::home_posture_rad());
  auto hold = std::make_unique<PostureHold>(m, model::home_posture_rad());
  SensorConfig c;
  c.imu_orientation_rad.bias = 0.01;
  c.imu_heading_rad = 0.3;
  auto sensors = std::make_unique<SensorModel>(m, c);
  SensorReadings r;
  std::size_t allocations = 0;
  for (int k = 0; k < 1000; ++k) {
    stand(*sim, *hold, 1);
    const testing::EigenMallocForbidden no_eigen_malloc;
    {
      const testing::AllocationGuard guard;
      sensors->sample(*sim, r);
      allocations += guard.count();
    }
  }
  EXPECT_EQ(allocations, 0u);
}

// --- configuration
// ---------------------------------------------------------------------------------

TEST(SensorModel, InvalidSettingsNameTheField) {
  SensorConfig c;
  c.ft_force_N.noise_std = -1.0;
  try {
    const SensorModel s(model::icub_model(), c);
    FAIL() << "negative noise accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SensorConfig.ft_force_N"), std::string::npos) << e.what();
  }
  c = SensorConfig{};
  c.encoder_rad.quantum = -1.0;
  EXPECT_THROW(SensorModel(model::icub_model(), c), std::invalid_argument);
  c = SensorConfig{};
  c.imu_heading_rad = std::nan("");
  EXPECT_THROW(SensorModel(model::icub_model(), c), std::invalid_argument);
}

}  // namespace
}  // namespace icub::sim
