// The foot F/T offset calibration of the crane start-up (control/ft_calibration.hpp) on synthetic
// sensor sequences built from the model: the exact free-foot readings of a posture and base
// orientation computed along the world frame (the load's weight m g_W and its CoM in world,
// rotated into each sensor frame; the calibrator goes through the IMU frame instead), plus known
// per-axis offsets and seeded zero-mean noise of the simulator's sensor models. It recovers the
// offsets within the noise's standard error, with the base upright or tilted; it refuses a foot
// that carries 50 N, a robot that moves or sways, a source that goes bad; add() does not
// allocate; and the estimator, fed the corrected readings, sees no contact wrench on a free foot.
#include "control/ft_calibration.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "control/estimator.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

using model::Vec3;

constexpr std::array<model::Frame, 2> kFtFrames = {model::Frame::kLeftFootFt,
                                                   model::Frame::kRightFootFt};
constexpr std::array<const char*, 2> kSensorNames = {"l_foot_ft_sensor", "r_foot_ft_sensor"};

// The sensor noise of sim/sensor_config.hpp's defaults, per axis.
constexpr double kForceNoiseN = 0.5;
constexpr double kTorqueNoiseNm = 0.02;
constexpr double kOrientationNoiseRad = 0.001;
constexpr double kGyroNoiseRadps = 0.002;

const model::RawFtSensor& raw_load(int f) {
  for (int i = 0; i < model::generated::kNumFtSensors; ++i) {
    if (std::string(model::generated::kFtSensors[i].name) == kSensorNames[f]) {
      return model::generated::kFtSensors[i];
    }
  }
  throw std::runtime_error("no foot F/T sensor in the model");
}

// Distinct offsets per foot and axis, of a plausible size (sensor frame).
std::array<FtWrench, 2> test_offsets() {
  std::array<FtWrench, 2> o;
  o[0].force_N = Vec3(3.1, -4.7, 12.5);
  o[0].torque_Nm = Vec3(0.21, -0.43, 0.07);
  o[1].force_N = Vec3(-6.2, 2.3, -8.9);
  o[1].torque_Nm = Vec3(-0.12, 0.35, -0.28);
  return o;
}

// A robot held still in the air: joints, base orientation in world, the IMU's heading offset.
struct Hanging {
  model::JointVector q_rad = model::home_posture_rad();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  double imu_heading_rad = 0.0;
  std::array<FtWrench, 2> offsets = test_offsets();
  std::array<Vec3, 2> extra_force_W{Vec3::Zero(), Vec3::Zero()};  // on each sole origin, world
};

// The exact sensors of h (no noise): the readings along the world frame.
SensorState exact_sensors(const Hanging& h) {
  const model::Model& m = model::icub_model();
  model::Data data;
  model::ConfigVector q = model::neutral_configuration();
  q.segment<4>(3) = h.q_WB.coeffs();
  q.tail<model::kNumJoints>() = h.q_rad;
  model::forward_kinematics(m, data, q);
  SensorState s;
  s.joint_position_rad = h.q_rad;
  const model::Mat3 R_WI = model::frame_pose(data, model::Frame::kImu).R;
  Eigen::Quaterniond q_EI(Eigen::AngleAxisd(h.imu_heading_rad, Vec3::UnitZ()).toRotationMatrix() *
                          R_WI);
  if (q_EI.w() < 0.0) q_EI.coeffs() = -q_EI.coeffs();
  s.imu.orientation_xyzw = q_EI.coeffs();
  s.imu.linear_acceleration_mps2 = R_WI.transpose() * -m.gravity_W;  // specific force, still
  for (int f = 0; f < 2; ++f) {
    const model::RawFtSensor& load = raw_load(f);
    const model::Se3& X_WS = model::frame_pose(data, kFtFrames[f]);
    const Vec3 weight_W = load.mass * m.gravity_W;
    const Vec3 com_W = X_WS.R * Vec3(load.p_SCom[0], load.p_SCom[1], load.p_SCom[2]);
    // A force on the sole reaches the leg through the sensor (sim/sensors.hpp's convention).
    const model::Se3& X_WSole =
        model::frame_pose(data, model::sole_frame(static_cast<model::Foot>(f)));
    const Vec3 force_W = weight_W + h.extra_force_W[f];
    const Vec3 torque_W = com_W.cross(weight_W) + (X_WSole.p - X_WS.p).cross(h.extra_force_W[f]);
    s.foot_ft[f].force_N = X_WS.R.transpose() * force_W + h.offsets[f].force_N;
    s.foot_ft[f].torque_Nm = X_WS.R.transpose() * torque_W + h.offsets[f].torque_Nm;
  }
  return s;
}

// Seeded zero-mean noise on the F/T, the IMU's orientation (small angles) and gyro.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : rng_(seed) {}
  void apply(SensorState& s) {
    for (int f = 0; f < 2; ++f) {
      for (int i = 0; i < 3; ++i) {
        s.foot_ft[f].force_N[i] += kForceNoiseN * normal_(rng_);
        s.foot_ft[f].torque_Nm[i] += kTorqueNoiseNm * normal_(rng_);
      }
    }
    Vec3 delta;
    for (int i = 0; i < 3; ++i) delta[i] = kOrientationNoiseRad * normal_(rng_);
    const Eigen::Vector4d& x = s.imu.orientation_xyzw;
    Eigen::Quaterniond q = Eigen::Quaterniond(x[3], x[0], x[1], x[2]) *
                           Eigen::Quaterniond(Eigen::AngleAxisd(delta.norm(), delta.normalized()));
    q.normalize();
    s.imu.orientation_xyzw = q.coeffs();
    for (int i = 0; i < 3; ++i) s.imu.angular_velocity_radps[i] = kGyroNoiseRadps * normal_(rng_);
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

FtCalibrationResult calibrate(const Hanging& h, std::uint64_t seed = 7) {
  FtCalibrator calibrator(model::icub_model(), FtCalibrationConfig{});
  Noise noise(seed);
  const SensorState exact = exact_sensors(h);
  int ticks = 0;
  while (!calibrator.done()) {
    SensorState s = exact;
    s.time_s = 0.001 * ticks++;
    noise.apply(s);
    calibrator.add(s);
  }
  EXPECT_EQ(ticks, FtCalibrationConfig{}.samples);
  return calibrator.result();
}

// Every offset axis within 5 standard errors of the F/T noise's mean over the window.
void expect_offsets_recovered(const FtCalibrationResult& r, const std::array<FtWrench, 2>& truth) {
  const double n = FtCalibrationConfig{}.samples;
  const double force_tol = 5.0 * kForceNoiseN / std::sqrt(n);
  const double torque_tol = 5.0 * kTorqueNoiseNm / std::sqrt(n);
  for (int f = 0; f < 2; ++f) {
    SCOPED_TRACE(kSensorNames[f]);
    const Vec3 df = r.feet[f].offset.force_N - truth[f].force_N;
    const Vec3 dt = r.feet[f].offset.torque_Nm - truth[f].torque_Nm;
    EXPECT_LT(df.cwiseAbs().maxCoeff(), force_tol) << df.transpose();
    EXPECT_LT(dt.cwiseAbs().maxCoeff(), torque_tol) << dt.transpose();
    // The spread is the noise's (the sample deviation of 1000 draws is within 10%).
    EXPECT_NEAR(r.feet[f].std_dev.force_N.maxCoeff(), kForceNoiseN, 0.1 * kForceNoiseN);
    std::printf("  %s: offset error force %.4f N, torque %.5f N m (tolerance %.4f, %.5f)\n",
                kSensorNames[f], df.cwiseAbs().maxCoeff(), dt.cwiseAbs().maxCoeff(), force_tol,
                torque_tol);
  }
}

TEST(FtLoad, FreeFootReadingIsTheLoadsWeightAboutTheSensor) {
  for (int f = 0; f < 2; ++f) {
    const FtLoad load = foot_ft_load(model::icub_model(), static_cast<model::Foot>(f));
    const model::RawFtSensor& raw = raw_load(f);
    EXPECT_EQ(load.mass_kg, raw.mass);
    const Vec3 g_S(1.0, -2.0, -9.5);
    const FtWrench w = free_foot_ft_reading(load, g_S);
    EXPECT_LT((w.force_N - raw.mass * g_S).norm(), 1e-12);
    // The moment of the weight about the sensor origin: zero about the axis through the CoM.
    EXPECT_NEAR(w.torque_Nm.dot(load.p_SCom), 0.0, 1e-12);
    EXPECT_NEAR(w.torque_Nm.dot(g_S), 0.0, 1e-12);
    EXPECT_GT(w.torque_Nm.norm(), 0.0);
  }
}

TEST(FtCalibrator, RecoversDistinctOffsetsPerAxis) {
  const Hanging h;
  const FtCalibrationResult r = calibrate(h);
  ASSERT_TRUE(r.ok()) << ft_calibration_status_name(r.status) << ": " << r.message.data();
  EXPECT_EQ(r.samples, FtCalibrationConfig{}.samples);
  EXPECT_STREQ(r.message.data(), "");
  expect_offsets_recovered(r, h.offsets);
  // The prediction is the load's weight (|m g|) and the mean posture the one held.
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(r.feet[f].predicted.force_N.norm(),
                raw_load(f).mass * model::icub_model().gravity_W.norm(), 1e-3);
  }
  EXPECT_LT((r.mean_joint_position_rad - h.q_rad).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FtCalibrator, TiltedBaseOtherPostureAndImuHeading) {
  Hanging h;
  h.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Vec3::UnitZ()) *
                              Eigen::AngleAxisd(0.25, Vec3::UnitX()) *
                              Eigen::AngleAxisd(-0.2, Vec3::UnitY()));
  h.imu_heading_rad = 2.1;
  // Legs and torso away from home: the feet's sensors are tilted differently from the base.
  for (const char* name : {"l_hip_pitch", "r_knee", "l_ankle_roll", "torso_pitch"}) {
    const int j = model::joint_index(name);
    h.q_rad[j] = 0.5 * (h.q_rad[j] + 0.5 * (model::icub_model().q_lower_rad[j] +
                                            model::icub_model().q_upper_rad[j]));
  }
  const FtCalibrationResult r = calibrate(h, 11);
  ASSERT_TRUE(r.ok()) << r.message.data();
  expect_offsets_recovered(r, h.offsets);
  // The load's weight now has all three components in each sensor frame.
  for (int f = 0; f < 2; ++f) {
    EXPECT_GT(r.feet[f].predicted.force_N.head<2>().norm(), 0.5);
  }
}

TEST(FtCalibrator, FootCarrying50NIsRefused) {
  Hanging h;
  // The right sole rests on something that carries 50 N (the crane too low); its sensor offset
  // points the same way, so the measured offset exceeds max_offset_force_N.
  h.extra_force_W[1] = Vec3(0.0, 0.0, 50.0);
  const FtCalibrationResult r = calibrate(h);
  EXPECT_EQ(r.status, FtCalibrationStatus::kFootNotFree);
  EXPECT_NE(std::string(r.message.data()).find("right foot offset force"), std::string::npos)
      << r.message.data();
  EXPECT_GT(r.feet[1].offset.force_N.norm(), FtCalibrationConfig{}.max_offset_force_N);
  // The same foot free with a large but plausible offset (45 N) passes.
  h.extra_force_W[1].setZero();
  h.offsets[1].force_N = Vec3(0.0, 45.0, 0.0);
  EXPECT_TRUE(calibrate(h).ok());
}

TEST(FtCalibrator, MovingOrSwayingRobotIsRefused) {
  const FtCalibrationConfig config;
  const int n = config.samples;
  struct Case {
    const char* name;
    const char* message;
    std::function<void(int, Hanging&, SensorState&)> motion;  // before / after the exact sensors
  };
  const int knee = model::joint_index("l_knee");
  const Case cases[] = {
      {"a knee moving at 0.1 rad/s", "velocity RMS",
       [&](int k, Hanging& h, SensorState& s) {
         h.q_rad[knee] = model::home_posture_rad()[knee] + 0.1 * 0.001 * k;
         s.joint_velocity_radps[knee] = 0.1;
       }},
      {"a knee drifting with no velocity reported", "moved",
       [&](int k, Hanging& h, SensorState&) {
         h.q_rad[knee] = model::home_posture_rad()[knee] + 0.05 * k / n;
       }},
      {"the crane swaying by 2 deg at 0.5 Hz", "tilt std",
       [&](int k, Hanging& h, SensorState&) {
         const double a = 0.035 * std::sin(2.0 * 3.14159265358979 * 0.5 * 0.001 * k);
         h.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitY()));
       }},
      {"a hand pushing on the left foot, 0 to 10 N", "left foot force std",
       [&](int k, Hanging& h, SensorState&) { h.extra_force_W[0] = Vec3(10.0 * k / n, 0.0, 0.0); }},
      {"the robot turning on the crane", "gyro RMS",
       [&](int, Hanging&, SensorState& s) { s.imu.angular_velocity_radps.z() += 0.1; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    FtCalibrator calibrator(model::icub_model(), config);
    Noise noise(3);
    for (int k = 0; !calibrator.done(); ++k) {
      Hanging h;
      SensorState unused;
      c.motion(k, h, unused);
      SensorState s = exact_sensors(h);
      noise.apply(s);
      c.motion(k, h, s);
      calibrator.add(s);
    }
    const FtCalibrationResult& r = calibrator.result();
    EXPECT_EQ(r.status, FtCalibrationStatus::kNotStill);
    EXPECT_NE(std::string(r.message.data()).find(c.message), std::string::npos) << r.message.data();
  }
}

TEST(FtCalibrator, BadSourceEndsTheWindowAndResetStartsOver) {
  FtCalibrator calibrator(model::icub_model(), FtCalibrationConfig{});
  const SensorState good = exact_sensors(Hanging{});
  for (int k = 0; k < 100; ++k) calibrator.add(good);
  EXPECT_FALSE(calibrator.done());
  EXPECT_EQ(calibrator.result().status, FtCalibrationStatus::kCollecting);
  SensorState bad = good;
  bad.foot_ft[1].status.valid = false;
  calibrator.add(bad);
  ASSERT_TRUE(calibrator.done());
  EXPECT_EQ(calibrator.result().status, FtCalibrationStatus::kInvalidSource);
  EXPECT_EQ(calibrator.result().samples, 100);
  EXPECT_NE(std::string(calibrator.result().message.data()).find("right foot F/T"),
            std::string::npos);
  calibrator.add(good);  // ignored once done
  EXPECT_EQ(calibrator.result().samples, 100);

  struct Case {
    const char* message;
    void (*tamper)(SensorState&);
  };
  const Case cases[] = {
      {"IMU", [](SensorState& s) { s.imu.status.age_s = 0.5; }},
      {"IMU", [](SensorState& s) { s.imu.orientation_xyzw *= 1.1; }},
      {"joint r_knee",
       [](SensorState& s) { s.joint_position_rad[model::joint_index("r_knee")] = std::nan(""); }},
      {"left foot F/T",
       [](SensorState& s) {
         s.foot_ft[0].torque_Nm.x() = std::numeric_limits<double>::infinity();
       }},
  };
  for (const Case& c : cases) {
    calibrator.reset();
    EXPECT_FALSE(calibrator.done());
    SensorState s = good;
    c.tamper(s);
    calibrator.add(s);
    EXPECT_EQ(calibrator.result().status, FtCalibrationStatus::kInvalidSource);
    EXPECT_NE(std::string(calibrator.result().message.data()).find(c.message), std::string::npos)
        << calibrator.result().message.data();
  }
  // After a reset a clean window calibrates.
  calibrator.reset();
  for (int k = 0; k < FtCalibrationConfig{}.samples; ++k) calibrator.add(good);
  ASSERT_TRUE(calibrator.result().ok());
  EXPECT_LT((calibrator.result().feet[0].offset.force_N - test_offsets()[0].force_N).norm(), 1e-9);
}

TEST(FtCalibrator, NoHeapAllocationInAdd) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off under ASan";
  FtCalibrator calibrator(model::icub_model(), FtCalibrationConfig{});
  Noise noise(5);
  const SensorState exact = exact_sensors(Hanging{});
  std::vector<SensorState> samples(static_cast<std::size_t>(FtCalibrationConfig{}.samples), exact);
  for (SensorState& s : samples) noise.apply(s);
  SensorState moving = exact;
  moving.joint_velocity_radps.setConstant(3.0);
  testing::AllocationGuard guard;
  {
    testing::EigenMallocForbidden no_eigen_malloc;
    for (const SensorState& s : samples) calibrator.add(s);  // the last one computes the result
    calibrator.reset();
    samples.back() = moving;  // refused at the end: the message is formatted in add()
    for (const SensorState& s : samples) calibrator.add(s);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_EQ(calibrator.result().status, FtCalibrationStatus::kNotStill);
  EXPECT_NE(std::string(calibrator.result().message.data()).find("velocity RMS"),
            std::string::npos);
}

// End to end: the estimator, fed the raw readings minus the calibrated offsets, sees no contact
// wrench on either free foot (and no contact); fed the raw readings, it sees the offsets.
TEST(FtCalibrator, EstimatorSeesNoContactWrenchOnFreeFeetAfterCalibration) {
  Hanging h;
  h.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.15, Vec3(1.0, 1.0, 0.0).normalized()));
  h.imu_heading_rad = -0.6;
  const FtCalibrationResult r = calibrate(h);
  ASSERT_TRUE(r.ok()) << r.message.data();

  const SensorState raw = exact_sensors(h);
  SensorState corrected = raw;
  for (int f = 0; f < 2; ++f) {
    corrected.foot_ft[f].force_N -= r.feet[f].offset.force_N;
    corrected.foot_ft[f].torque_Nm -= r.feet[f].offset.torque_Nm;
  }
  auto contact_force = [](const SensorState& s, int f) {
    Estimator estimator(model::icub_model(), EstimatorConfig{});
    model::Data data;
    for (int k = 0; k < 300; ++k) estimator.update(s, data);
    EXPECT_TRUE(estimator.state().ready);
    EXPECT_FALSE(estimator.state().feet[f].in_contact);
    return estimator.state().feet[f];
  };
  const double n = FtCalibrationConfig{}.samples;
  for (int f = 0; f < 2; ++f) {
    SCOPED_TRACE(kSensorNames[f]);
    const FootEstimate foot = contact_force(corrected, f);
    // Within the calibration's standard error (5 sigma on each of 3 axes).
    EXPECT_LT(foot.force_W.norm(), std::sqrt(3.0) * 5.0 * kForceNoiseN / std::sqrt(n));
    std::printf("  %s: free-foot contact force after calibration %.4f N (without: %.2f N)\n",
                kSensorNames[f], foot.force_W.norm(), contact_force(raw, f).force_W.norm());
    EXPECT_NEAR(contact_force(raw, f).force_W.norm(), h.offsets[f].force_N.norm(), 1e-9);
  }
}

TEST(FtCalibrator, ConfigErrorsNameTheField) {
  auto message_of = [](const FtCalibrationConfig& c) {
    try {
      FtCalibrator calibrator(model::icub_model(), c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FtCalibrationConfig c;
  c.samples = 0;
  EXPECT_NE(message_of(c).find("startup.crane.calibration.samples"), std::string::npos);
  c = FtCalibrationConfig{};
  c.max_offset_force_N = std::nan("");
  EXPECT_NE(message_of(c).find("startup.crane.calibration.max_offset_force_N"), std::string::npos);
  c = FtCalibrationConfig{};
  c.max_tilt_std_rad = -1.0;
  EXPECT_NE(message_of(c).find("startup.crane.calibration.max_tilt_std_rad"), std::string::npos);
  EXPECT_EQ(message_of(FtCalibrationConfig{}), "");
}

}  // namespace
}  // namespace icub::control
