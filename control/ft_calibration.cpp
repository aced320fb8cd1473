#include "control/ft_calibration.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "model/kinematics.hpp"

namespace icub::control {

using model::Vec3;

namespace {

constexpr std::array<model::Frame, 2> kFtFrames = {model::Frame::kLeftFootFt,
                                                   model::Frame::kRightFootFt};
constexpr std::array<const char*, 2> kFtSensorNames = {"l_foot_ft_sensor", "r_foot_ft_sensor"};
constexpr std::array<const char*, 2> kFootNames = {"left", "right"};

bool fresh(const SourceStatus& s, double max_age) noexcept {
  return s.valid && s.age_s <= max_age;  // false for a NaN age
}

}  // namespace

FtLoad foot_ft_load(const model::Model& model, model::Foot foot) {
  const int f = static_cast<int>(foot);
  const model::RawFtSensor* raw = nullptr;
  for (int i = 0; i < model::generated::kNumFtSensors; ++i) {  // NOLINT(modernize-loop-convert)
    if (std::string_view(kFtSensorNames[f]) == model::generated::kFtSensors[i].name) {
      raw = &model::generated::kFtSensors[i];
    }
  }
  if (raw == nullptr || raw->body != model.frame_body[model::index(kFtFrames[f])]) {
    throw std::invalid_argument(std::string("model::generated::kFtSensors: expected ") +
                                kFtSensorNames[f] +
                                " on the body of its foot_ft frame (regenerate with the default "
                                "--ft-sensors)");
  }
  return FtLoad{raw->mass, Vec3(raw->p_SCom[0], raw->p_SCom[1], raw->p_SCom[2])};
}

const char* ft_calibration_status_name(FtCalibrationStatus status) noexcept {
  switch (status) {
    case FtCalibrationStatus::kCollecting:
      return "collecting";
    case FtCalibrationStatus::kOk:
      return "ok";
    case FtCalibrationStatus::kInvalidSource:
      return "invalid_source";
    case FtCalibrationStatus::kNotStill:
      return "not_still";
    case FtCalibrationStatus::kFootNotFree:
      return "foot_not_free";
  }
  return "unknown";
}

template <int N>
void FtCalibrator::Stats<N>::reset() noexcept {
  mean.setZero();
  m2.setZero();
  min.setConstant(std::numeric_limits<double>::infinity());
  max.setConstant(-std::numeric_limits<double>::infinity());
}

template <int N>
void FtCalibrator::Stats<N>::add(const Eigen::Matrix<double, N, 1>& x, int n) noexcept {
  const Eigen::Matrix<double, N, 1> delta = x - mean;
  mean += delta / static_cast<double>(n);
  m2 += delta.cwiseProduct(x - mean);
  min = min.cwiseMin(x);
  max = max.cwiseMax(x);
}

FtCalibrator::FtCalibrator(const model::Model& model, const FtCalibrationConfig& config)
    : model_(model), config_(config) {
  const FtCalibrationConfig& c = config;
  // Named as the configuration files do (the crane start-up's calibration).
  config::check_fields("startup.crane.calibration", c);
  if (!model.gravity_W.allFinite() || !(model.gravity_W.norm() > 0.0)) {
    throw std::invalid_argument("model.gravity_W: expected a finite, non-zero vector (m/s^2)");
  }
  for (int f = 0; f < 2; ++f) load_[f] = foot_ft_load(model, static_cast<model::Foot>(f));
  gravity_norm_ = model.gravity_W.norm();
  reset();
}

void FtCalibrator::reset() noexcept {
  n_ = 0;
  ft_.reset();
  q_.reset();
  qdot_sq_sum_.setZero();
  g_dir_I_.reset();
  gyro_sq_sum_ = 0.0;
  result_ = FtCalibrationResult{};
}

void FtCalibrator::add(const SensorState& s) noexcept {
  if (done()) return;
  const double max_age = config_.max_stale_s;

  // Every source of every sample: a gap would bias the means toward the samples around it.
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (!fresh(s.joint_status[j], max_age) || !std::isfinite(s.joint_position_rad[j]) ||
        !std::isfinite(s.joint_velocity_radps[j])) {
      refuse(FtCalibrationStatus::kInvalidSource, "joint ", model::kJointNames[j],
             " invalid or stale at sample ", n_ + 1);
      return;
    }
  }
  Eigen::Matrix<double, 12, 1> ft;
  for (int f = 0; f < 2; ++f) {
    const FtMeasurement& m = s.foot_ft[f];
    if (!fresh(m.status, max_age) || !m.force_N.allFinite() || !m.torque_Nm.allFinite()) {
      refuse(FtCalibrationStatus::kInvalidSource, kFootNames[f],
             " foot F/T invalid or stale at sample ", n_ + 1);
      return;
    }
    ft.segment<3>(6 * f) = m.force_N;
    ft.segment<3>(6 * f + 3) = m.torque_Nm;
  }
  const ImuMeasurement& imu = s.imu;
  if (!fresh(imu.status, max_age) || !imu.orientation_xyzw.allFinite() ||
      !imu.angular_velocity_radps.allFinite() ||
      !(std::abs(imu.orientation_xyzw.norm() - 1.0) <= config_.quaternion_norm_tolerance)) {
    refuse(FtCalibrationStatus::kInvalidSource, "IMU invalid or stale at sample ", n_ + 1);
    return;
  }

  // Gravity's direction in the IMU frame: g_I = R_EI^T g_W / |g| (E and W share the vertical).
  const Eigen::Vector4d& x = imu.orientation_xyzw;
  const Eigen::Quaterniond q_EI = Eigen::Quaterniond(x[3], x[0], x[1], x[2]).normalized();
  const Vec3 g_dir_I = q_EI.conjugate() * (model_.gravity_W / gravity_norm_);

  ++n_;
  ft_.add(ft, n_);
  q_.add(s.joint_position_rad, n_);
  qdot_sq_sum_ += s.joint_velocity_radps.cwiseAbs2();
  g_dir_I_.add(g_dir_I, n_);
  gyro_sq_sum_ += imu.angular_velocity_radps.squaredNorm();
  if (n_ >= config_.samples) finish();
}

// The window is full: the statistics, the prediction at the mean posture and the offsets.
void FtCalibrator::finish() noexcept {
  FtCalibrationResult& r = result_;
  const double n = static_cast<double>(n_);
  r.samples = n_;
  r.mean_joint_position_rad = q_.mean;
  r.gravity_I = gravity_norm_ * g_dir_I_.mean.normalized();

  const Eigen::Matrix<double, 12, 1> ft_std = (ft_.m2 / n).cwiseSqrt();
  r.tilt_std_rad = (g_dir_I_.m2 / n).cwiseSqrt().maxCoeff();
  r.gyro_rms_radps = std::sqrt(gyro_sq_sum_ / n);
  int worst_joint = 0;
  r.joint_velocity_rms_radps = (qdot_sq_sum_ / n).cwiseSqrt().maxCoeff(&worst_joint);
  int widest_joint = 0;
  r.joint_range_rad = (q_.max - q_.min).maxCoeff(&widest_joint);

  // Gravity in each sensor frame at the mean posture: g_S = R_BS^T R_BI g_I.
  model::ConfigVector q = model::neutral_configuration();
  q.tail<model::kNumJoints>() = q_.mean;
  model::forward_kinematics(model_, data_B_, q);
  const Vec3 g_B = model::frame_pose(data_B_, model::Frame::kImu).R * r.gravity_I;
  for (int f = 0; f < 2; ++f) {
    FtFootCalibration& foot = r.feet[f];
    const Vec3 g_S = model::frame_pose(data_B_, kFtFrames[f]).R.transpose() * g_B;
    foot.predicted = free_foot_ft_reading(load_[f], g_S);
    foot.mean.force_N = ft_.mean.segment<3>(6 * f);
    foot.mean.torque_Nm = ft_.mean.segment<3>(6 * f + 3);
    foot.std_dev.force_N = ft_std.segment<3>(6 * f);
    foot.std_dev.torque_Nm = ft_std.segment<3>(6 * f + 3);
    foot.offset.force_N = foot.mean.force_N - foot.predicted.force_N;
    foot.offset.torque_Nm = foot.mean.torque_Nm - foot.predicted.torque_Nm;
  }

  // Stillness first: a moving robot's means say nothing about the offsets.
  const FtCalibrationConfig& c = config_;
  for (int f = 0; f < 2; ++f) {
    const FtFootCalibration& foot = r.feet[f];
    if (foot.std_dev.force_N.maxCoeff() > c.max_force_std_N) {
      refuse(FtCalibrationStatus::kNotStill, kFootNames[f], " foot force std ",
             foot.std_dev.force_N.maxCoeff(), " N > max_force_std_N ", c.max_force_std_N);
      return;
    }
    if (foot.std_dev.torque_Nm.maxCoeff() > c.max_torque_std_Nm) {
      refuse(FtCalibrationStatus::kNotStill, kFootNames[f], " foot torque std ",
             foot.std_dev.torque_Nm.maxCoeff(), " N m > max_torque_std_Nm ", c.max_torque_std_Nm);
      return;
    }
  }
  if (r.tilt_std_rad > c.max_tilt_std_rad) {
    refuse(FtCalibrationStatus::kNotStill, "IMU tilt std ", r.tilt_std_rad,
           " rad > max_tilt_std_rad ", c.max_tilt_std_rad);
    return;
  }
  if (r.gyro_rms_radps > c.max_gyro_rms_radps) {
    refuse(FtCalibrationStatus::kNotStill, "gyro RMS ", r.gyro_rms_radps,
           " rad/s > max_gyro_rms_radps ", c.max_gyro_rms_radps);
    return;
  }
  if (r.joint_velocity_rms_radps > c.max_joint_velocity_rms_radps) {
    refuse(FtCalibrationStatus::kNotStill, "joint ", model::kJointNames[worst_joint],
           " velocity RMS ", r.joint_velocity_rms_radps, " rad/s > max_joint_velocity_rms_radps ",
           c.max_joint_velocity_rms_radps);
    return;
  }
  if (r.joint_range_rad > c.max_joint_range_rad) {
    refuse(FtCalibrationStatus::kNotStill, "joint ", model::kJointNames[widest_joint], " moved ",
           r.joint_range_rad, " rad > max_joint_range_rad ", c.max_joint_range_rad);
    return;
  }
  for (int f = 0; f < 2; ++f) {
    const FtWrench& o = r.feet[f].offset;
    if (o.force_N.norm() > c.max_offset_force_N) {
      refuse(FtCalibrationStatus::kFootNotFree, kFootNames[f], " foot offset force ",
             o.force_N.norm(), " N > max_offset_force_N ", c.max_offset_force_N,
             " (foot not free?)");
      return;
    }
    if (o.torque_Nm.norm() > c.max_offset_torque_Nm) {
      refuse(FtCalibrationStatus::kFootNotFree, kFootNames[f], " foot offset torque ",
             o.torque_Nm.norm(), " N m > max_offset_torque_Nm ", c.max_offset_torque_Nm,
             " (foot not free?)");
      return;
    }
  }
  r.status = FtCalibrationStatus::kOk;
  r.message[0] = '\0';
}

}  // namespace icub::control
