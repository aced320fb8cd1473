// Foot F/T offset calibration for the crane start-up (docs/design.md, start-up): with the robot
// held by the crane, feet free and still in the home posture, a perfect foot F/T reads only the
// weight of the load below it (the foot link, model::generated::kFtSensors). The calibrator
// averages each foot's reading, the joint positions and the IMU's gravity direction over a window
// and gives offset = mean reading - predicted free-foot reading, per foot, in the sensor frame S.
// The host subtracts the offsets from the raw readings; the estimator then sees offset-free
// readings.
//
// Reading convention (control/sensor_state.hpp, sim/sensors.hpp): child_to_parent, the wrench the
// load exerts on the leg, sensor frame, moment about the sensor origin. Standing still with no
// contact that is the load's weight: force m g_S, torque p_SCom x (m g_S).
//
// Gravity in S: the IMU's orientation R_EI (E gravity-aligned, heading arbitrary) gives
// g_I = R_EI^T g_W (the heading does not matter: g_W is vertical), then g_S = R_BS^T R_BI g_I from
// the kinematics at the mean joint positions (imu_frame and the F/T frames relative to the base).
// The orientation and not the accelerometer: it is what the estimator uses to remove the same
// weight (control/estimator.hpp), so a tilt error of the IMU cancels between calibration and use,
// and an accelerometer bias of 0.05 m/s^2 would tilt g by 5 mrad. Crane sway shows in the
// readings' spread and the tilt's spread, which refuse the window.
//
// Refusals (FtCalibrationStatus): a source invalid, non-finite or stale in any sample of the
// window (ends the window at once); at the window's end, a robot that was not still (the F/T, tilt,
// gyro or joint statistics beyond FtCalibrationConfig's bounds) or a foot that was not free (an
// offset beyond a plausible sensor offset: the foot touches something). Checked in that order.
//
// Real-time: the constructor validates (std::invalid_argument naming the field) and may
// allocate; reset(), add() and the accessors are noexcept and do not allocate.
#pragma once

#include <array>
#include <charconv>

#include "control/config_fields.hpp"
#include "control/sensor_state.hpp"
#include "model/data.hpp"
#include "model/foot_geometry.hpp"

namespace icub::control {

// A wrench in one frame's axes, moment about that frame's origin (N, N m).
struct FtWrench {
  model::Vec3 force_N = model::Vec3::Zero();
  model::Vec3 torque_Nm = model::Vec3::Zero();
};

// The load below a foot F/T sensor: the part of the foot body the sensor carries.
struct FtLoad {
  double mass_kg = 0.0;
  model::Vec3 p_SCom = model::Vec3::Zero();  // load CoM in the sensor frame S, m
};

// The load below foot's F/T sensor, from model::generated::kFtSensors. Configure time: throws
// std::invalid_argument if the model has no such sensor on the body of its foot_ft frame.
FtLoad foot_ft_load(const model::Model& model, model::Foot foot);

// The wrench a load's weight puts on its sensor, moment about the sensor origin, in the axes A in
// which p_ACom (the load CoM relative to the sensor origin, m) and gravity_A (m/s^2) are given:
// force m g, torque p x (m g). The one formula for the estimator's weight removal and the
// calibration's prediction.
inline FtWrench load_weight_wrench(double mass_kg, const model::Vec3& p_ACom,
                                   const model::Vec3& gravity_A) noexcept {
  FtWrench w;
  w.force_N = mass_kg * gravity_A;
  w.torque_Nm = p_ACom.cross(w.force_N);
  return w;
}

// What a still, free foot's F/T reads (child_to_parent, sensor frame S, about its origin) with
// gravity gravity_S (m/s^2, S axes).
inline FtWrench free_foot_ft_reading(const FtLoad& load, const model::Vec3& gravity_S) noexcept {
  return load_weight_wrench(load.mass_kg, load.p_SCom, gravity_S);
}

// Bounds default to about 4-5x the noise of the simulator's sensor models (sim/sensor_config.hpp:
// F/T 0.5 N and 0.02 N m, IMU orientation 1 mrad and gyro 2 mrad/s per axis), which are of the
// order of iCub's strain boards and IMU.
struct FtCalibrationConfig {
  int samples = 1000;                       // ticks averaged (1 s at 1 kHz, 10 s at 100 Hz), >= 10
  double max_stale_s = 0.02;                // a source older than this in any sample refuses, s
  double quaternion_norm_tolerance = 0.01;  // | |q| - 1 | above this: the IMU sample is invalid
  // Stillness over the window. Standard deviations, not max - min: they do not grow with the
  // window's length on Gaussian noise, and a drift of range d has deviation d / sqrt(12).
  double max_force_std_N = 2.0;      // per axis of each foot's force, N
  double max_torque_std_Nm = 0.1;    // per axis of each foot's torque, N m
  double max_tilt_std_rad = 0.005;   // per axis of the IMU's unit gravity direction, rad
  double max_gyro_rms_radps = 0.05;  // RMS of |angular velocity| (bias included), rad/s
  // Per joint: RMS of the boards' velocity, rad/s, and max - min of the position, rad (1 icubdeg
  // encoders step by 9.6e-5 rad).
  double max_joint_velocity_rms_radps = 0.05;
  double max_joint_range_rad = 0.005;
  // A foot is free if its offsets stay below these (a plausible sensor offset); 50 N is about a
  // sixth of the robot's weight, far more than the 3.8 N load itself.
  double max_offset_force_N = 50.0;   // |offset force|, N
  double max_offset_torque_Nm = 5.0;  // |offset torque|, N m
};

template <class V>
void visit(V& v, FtCalibrationConfig& c) {
  using namespace config;
  v.integer("samples", c.samples, "ticks averaged", at_least(10));
  v.number("max_stale_s", c.max_stale_s, "s, a source older than this in any sample refuses",
           open_closed(0.0, 3600.0));
  v.number("quaternion_norm_tolerance", c.quaternion_norm_tolerance,
           "| |q| - 1 | above this: the IMU sample is invalid", open(0.0, 0.5));
  v.number("max_force_std_N", c.max_force_std_N,
           "N, standard deviation per axis of each foot's force", positive());
  v.number("max_torque_std_Nm", c.max_torque_std_Nm,
           "N m, standard deviation per axis of each foot's torque", positive());
  v.number("max_tilt_std_rad", c.max_tilt_std_rad,
           "rad, standard deviation per axis of the IMU's gravity direction", positive());
  v.number("max_gyro_rms_radps", c.max_gyro_rms_radps, "rad/s, RMS of |angular velocity|",
           positive());
  v.number("max_joint_velocity_rms_radps", c.max_joint_velocity_rms_radps,
           "rad/s, RMS of each joint's velocity", positive());
  v.number("max_joint_range_rad", c.max_joint_range_rad, "rad, each joint's max - min position",
           positive());
  v.number("max_offset_force_N", c.max_offset_force_N,
           "N, |offset force| of a free foot (more: the foot touches something)", positive());
  v.number("max_offset_torque_Nm", c.max_offset_torque_Nm, "N m, |offset torque| of a free foot",
           positive());
}

enum class FtCalibrationStatus {
  kCollecting,     // the window is not full yet
  kOk,             // offsets valid
  kInvalidSource,  // a joint, F/T or IMU sample invalid, non-finite or stale
  kNotStill,       // a spread or speed beyond its bound
  kFootNotFree,    // an offset beyond max_offset_*: the foot carries or touches something
};

const char* ft_calibration_status_name(FtCalibrationStatus status) noexcept;

struct FtFootCalibration {
  FtWrench offset;     // mean - predicted: subtract from the raw readings (S)
  FtWrench predicted;  // the free-foot reading the model predicts (S)
  FtWrench mean;       // the mean raw reading over the window (S)
  FtWrench std_dev;    // per-axis standard deviation of the raw reading (S)
};

struct FtCalibrationResult {
  FtCalibrationStatus status = FtCalibrationStatus::kCollecting;
  std::array<char, 160> message{};  // NUL-terminated, why it refused ("" when kOk or collecting)
  int samples = 0;                  // samples in the window (up to the refusal)
  std::array<FtFootCalibration, 2> feet{};  // index static_cast<int>(model::Foot): left, right
  model::JointVector mean_joint_position_rad = model::JointVector::Zero();
  model::Vec3 gravity_I = model::Vec3::Zero();  // mean gravity in the IMU frame, m/s^2
  // The stillness statistics that were checked (worst axis or joint).
  double tilt_std_rad = 0.0;
  double gyro_rms_radps = 0.0;
  double joint_velocity_rms_radps = 0.0;
  double joint_range_rad = 0.0;

  bool ok() const noexcept { return status == FtCalibrationStatus::kOk; }
};

class FtCalibrator {
 public:
  // model: kept by reference (must outlive the calibrator). Throws std::invalid_argument naming
  // the FtCalibrationConfig field, or the model's missing foot F/T sensor.
  FtCalibrator(const model::Model& model, const FtCalibrationConfig& config);

  // Starts a new window.
  void reset() noexcept;
  // One tick's sensors; ignored once done(). The last sample of the window computes the result.
  void add(const SensorState& sensors) noexcept;
  // The window is full or was refused: result() is final until reset().
  bool done() const noexcept { return result_.status != FtCalibrationStatus::kCollecting; }
  const FtCalibrationResult& result() const noexcept { return result_; }
  const FtCalibrationConfig& config() const noexcept { return config_; }

 private:
  // Mean, M2 (Welford), min and max per component.
  template <int N>
  struct Stats {
    Eigen::Matrix<double, N, 1> mean, m2, min, max;
    void reset() noexcept;
    void add(const Eigen::Matrix<double, N, 1>& x, int n) noexcept;  // n: count after this one
  };

  // Writes the reason into result_.message, a fixed buffer, from its pieces: text as it is, an
  // int in decimal, a double as %.3g would (std::to_chars: no heap, no locale, no I/O; the
  // start-up calls it per period; tests/control/ft_calibration_test.cpp, NoHeapAllocationInAdd).
  template <class... Pieces>
  void refuse(FtCalibrationStatus status, const Pieces&... pieces) noexcept {
    result_.status = status;
    result_.samples = n_;
    char* out = result_.message.data();
    char* const end = out + result_.message.size() - 1;  // room for the NUL
    (append(out, end, pieces), ...);
    *out = '\0';
  }
  static void append(char*& out, char* end, const char* text) noexcept {
    while (out < end && *text != '\0') *out++ = *text++;
  }
  static void append(char*& out, char* end, int x) noexcept {
    out = std::to_chars(out, end, x).ptr;  // ptr == end when it does not fit
  }
  static void append(char*& out, char* end, double x) noexcept {
    out = std::to_chars(out, end, x, std::chars_format::general, 3).ptr;
  }
  void finish() noexcept;

  const model::Model& model_;
  FtCalibrationConfig config_;
  std::array<FtLoad, 2> load_{};
  double gravity_norm_ = 9.81;
  model::Data data_B_;  // kinematics with the base at the identity

  int n_ = 0;
  Stats<12> ft_;  // left force, left torque, right force, right torque (S)
  Stats<model::kNumJoints> q_;
  model::JointVector qdot_sq_sum_ = model::JointVector::Zero();
  Stats<3> g_dir_I_;  // unit gravity direction in the IMU frame
  double gyro_sq_sum_ = 0.0;
  FtCalibrationResult result_;
};

}  // namespace icub::control
