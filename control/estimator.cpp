#include "control/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "control/command.hpp"
#include "model/centroidal.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"

namespace icub::control {

using model::Mat3;
using model::Vec3;

namespace {

constexpr std::array<model::Frame, 2> kFtFrames = {model::Frame::kLeftFootFt,
                                                   model::Frame::kRightFootFt};

using config::require;

double wrap_angle(double a) noexcept { return std::atan2(std::sin(a), std::cos(a)); }

// Heading of a rotation: the twist angle about world z (R = Rz(yaw) R_swing with R_swing about a
// horizontal axis). Defined for every tilt short of upside down, unlike the projected x axis.
double yaw_of(const Eigen::Quaterniond& q) noexcept {
  return wrap_angle(2.0 * std::atan2(q.z(), q.w()));
}

Eigen::Quaterniond quat_exp(const Vec3& r) noexcept {
  const double angle = r.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z());
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
}

// Rotation vector of q (shortest rotation).
Vec3 quat_log(const Eigen::Quaterniond& q) noexcept {
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  const Vec3 u = sign * q.vec();
  const double s = u.norm();
  if (s < 1e-12) return 2.0 * u;
  return (2.0 * std::atan2(s, sign * q.w()) / s) * u;
}

Eigen::Quaterniond rot_z(double angle) noexcept {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vec3::UnitZ()));
}

}  // namespace

Estimator::Estimator(const model::Model& model, const EstimatorConfig& config)
    : model_(model), config_(config) {
  const EstimatorConfig& c = config;
  // Messages name the fields as the configuration files do (controller.estimator.*).
  config::check_fields("controller.estimator", c);
  require(c.joint_velocity_cutoff_hz < 0.5 / c.period_s,
          "controller.estimator.joint_velocity_cutoff_hz",
          "below the Nyquist frequency 0.5 / controller.estimator.period_s (Hz)");
  require(c.gyro_bias_window_s >= c.period_s, "controller.estimator.gyro_bias_window_s",
          ">= controller.estimator.period_s (s)");
  require(c.contact_on_N > c.contact_off_N, "controller.estimator.contact_on_N",
          "> controller.estimator.contact_off_N (N)");
  if (!(model.gravity_W.z() < 0.0) || !model.gravity_W.allFinite()) {
    throw std::invalid_argument("model.gravity_W: expected a finite vector with z < 0 (z up)");
  }

  // The loads below the foot F/T sensors.
  for (int f = 0; f < 2; ++f) load_[f] = foot_ft_load(model, static_cast<model::Foot>(f));

  // Each section's pole sits at cutoff / sqrt(sqrt(2) - 1), so that the cascade is -3 dB at the
  // cutoff; exact discretisation of the pole.
  const double pole_radps =
      2.0 * std::numbers::pi * c.joint_velocity_cutoff_hz / std::sqrt(std::sqrt(2.0) - 1.0);
  velocity_alpha_ = 1.0 - std::exp(-pole_radps * c.period_s);
  orientation_gain_ = 1.0 - std::exp(-c.period_s / c.orientation_time_constant_s);
  bias_window_ticks_ =
      std::max(1, static_cast<int>(std::lround(c.gyro_bias_window_s / c.period_s)));
  reset();
}

double Estimator::joint_velocity_delay_s() const noexcept {
  return 2.0 * (1.0 - velocity_alpha_) / velocity_alpha_ * config_.period_s;
}

void Estimator::reset() noexcept {
  have_joints_ = false;
  // Until a joint reports, its position is 0 clamped to its range.
  q_joints_ = model::JointVector::Zero().cwiseMax(model_.q_lower_rad).cwiseMin(model_.q_upper_rad);
  qdot_raw_.setZero();
  qdot_stage1_.setZero();
  qdot_filtered_.setZero();
  for (int f = 0; f < 2; ++f) {
    ft_force_S_[f].setZero();
    ft_torque_S_[f].setZero();
    anchor_W_[f].setZero();
  }
  primary_ = -1;
  for (Mat3& R : anchor_R_W_) R.setIdentity();
  R_WB_last_.setIdentity();
  held_by_ = -1;
  q_EI_.setIdentity();
  gyro_I_.setZero();
  imu_samples_ = 0;
  gyro_sum_.setZero();
  heading_cos_sum_ = 0.0;
  heading_sin_sum_ = 0.0;
  heading_offset_rad_ = 0.0;
  imu_sample_good_ = false;
  filter_ticks_ = 0;
  q_EI_filtered_.setIdentity();
  gyro_stage1_.setZero();
  gyro_filtered_.setZero();
  q_WI_.setIdentity();
  p_WB_.setZero();
  v_WB_.setZero();
  plane_z_ = 0.0;
  state_ = EstimatedState{};
  state_.q.tail<model::kNumJoints>() = q_joints_;
}

// Takes this tick's samples that pass the checks, keeps the last good ones otherwise, and runs
// the joint-velocity filter.
void Estimator::accept_inputs(const SensorState& s) noexcept {
  std::uint32_t faults = kFaultNone;
  const double max_age = config_.max_stale_s;
  const double margin = config_.joint_limit_margin_rad;

  // Consecutive bad ticks of a source (saturating: no overflow however long it lasts).
  auto count = [](int& ticks, bool bad) noexcept {
    ticks = bad ? (ticks < std::numeric_limits<int>::max() ? ticks + 1 : ticks) : 0;
  };
  for (int j = 0; j < model::kNumJoints; ++j) {
    const SourceStatus& st = s.joint_status[j];
    const bool stale = !(st.age_s <= max_age);
    if (stale) faults |= kFaultStaleSensor;
    const double q = s.joint_position_rad[j];
    const double qd = s.joint_velocity_radps[j];
    const bool ok = st.valid && std::isfinite(q) && std::isfinite(qd) &&
                    q >= model_.q_lower_rad[j] - margin && q <= model_.q_upper_rad[j] + margin &&
                    std::abs(qd) <= config_.max_joint_speed_radps;
    if (ok) {
      q_joints_[j] = q;
      qdot_raw_[j] = qd;
    } else {
      faults |= kFaultInvalidJoint;
    }
    count(state_.joint_bad_ticks[static_cast<std::size_t>(j)], stale || !ok);
  }
  if (!have_joints_) {
    qdot_stage1_ = qdot_raw_;  // start settled: no transient from zero
    qdot_filtered_ = qdot_raw_;
    have_joints_ = true;
  }
  qdot_stage1_ += velocity_alpha_ * (qdot_raw_ - qdot_stage1_);
  qdot_filtered_ += velocity_alpha_ * (qdot_stage1_ - qdot_filtered_);

  for (int f = 0; f < 2; ++f) {
    const FtMeasurement& ft = s.foot_ft[f];
    const bool stale = !(ft.status.age_s <= max_age);
    if (stale) faults |= kFaultStaleSensor;
    const bool ok = ft.status.valid && ft.force_N.allFinite() && ft.torque_Nm.allFinite();
    if (ok) {
      ft_force_S_[f] = ft.force_N;
      ft_torque_S_[f] = ft.torque_Nm;
    } else {
      faults |= kFaultInvalidFt;
    }
    count(state_.ft_bad_ticks[static_cast<std::size_t>(f)], stale || !ok);
  }

  // The accelerometer is not used, so it is not checked.
  const ImuMeasurement& imu = s.imu;
  const bool imu_stale = !(imu.status.age_s <= max_age);
  if (imu_stale) faults |= kFaultStaleSensor;
  const double norm = imu.orientation_xyzw.norm();
  imu_sample_good_ = imu.status.valid && imu.orientation_xyzw.allFinite() &&
                     imu.angular_velocity_radps.allFinite() &&
                     std::abs(norm - 1.0) <= config_.quaternion_norm_tolerance;
  if (imu_sample_good_) {
    const Eigen::Vector4d& x = imu.orientation_xyzw;
    q_EI_ = Eigen::Quaterniond(x[3], x[0], x[1], x[2]);
    q_EI_.normalize();
    gyro_I_ = imu.angular_velocity_radps;
  } else {
    faults |= kFaultInvalidImu;
  }
  count(state_.imu_bad_ticks, imu_stale || !imu_sample_good_);
  state_.faults = faults;
}

// Heading offset and gyro bias (averaged over the window before ready), then R_WI from the
// complementary filter, kept in the IMU's earth frame E so that the heading offset stays apart.
// Its gain starts at 1/n, the running mean of the orientation while the robot stands still, and
// falls to the steady gain.
void Estimator::update_orientation(const Eigen::Quaterniond& q_BI,
                                   const Eigen::Quaterniond& q_BHeadingSole) noexcept {
  if (!state_.ready && imu_sample_good_) {
    const double offset =
        wrap_angle(yaw_of(q_EI_ * q_BI.conjugate() * q_BHeadingSole) - config_.initial_yaw_rad);
    heading_cos_sum_ += std::cos(offset);
    heading_sin_sum_ += std::sin(offset);
    heading_offset_rad_ = std::atan2(heading_sin_sum_, heading_cos_sum_);
    gyro_sum_ += gyro_I_;
    ++imu_samples_;
    state_.gyro_bias_radps = gyro_sum_ / static_cast<double>(imu_samples_);
    if (imu_samples_ >= bias_window_ticks_) state_.ready = true;
  }
  if (imu_samples_ == 0) {
    q_WI_ = rot_z(-heading_offset_rad_) * q_EI_;  // no good sample yet
    return;
  }
  // Without a good sample the filter holds its state (the base comes from the feet meanwhile):
  // propagating a stale gyro would only drift it.
  if (!imu_sample_good_ && filter_ticks_ > 0) return;
  const Vec3 omega_I = gyro_I_ - state_.gyro_bias_radps;
  if (filter_ticks_ == 0) {
    q_EI_filtered_ = q_EI_;
    gyro_stage1_ = omega_I;
    gyro_filtered_ = omega_I;
  } else {
    const double gain = std::max(orientation_gain_, 1.0 / static_cast<double>(filter_ticks_ + 1));
    const Eigen::Quaterniond q_pred = q_EI_filtered_ * quat_exp(omega_I * config_.period_s);
    q_EI_filtered_ = q_pred * quat_exp(gain * quat_log(q_pred.conjugate() * q_EI_));
    q_EI_filtered_.normalize();
  }
  if (filter_ticks_ < std::numeric_limits<int>::max()) ++filter_ticks_;
  q_WI_ = rot_z(-heading_offset_rad_) * q_EI_filtered_;
  q_WI_.normalize();
  // The angular velocity's low-pass: the same as the joints' (see the header).
  gyro_stage1_ += velocity_alpha_ * (omega_I - gyro_stage1_);
  gyro_filtered_ += velocity_alpha_ * (gyro_stage1_ - gyro_filtered_);
}

// Anchors and base position from the configured initial pose (robot standing on both feet).
void Estimator::initialise_pose(const Mat3& R_WB,
                                const std::array<model::Se3, 2>& X_BSole) noexcept {
  std::array<Vec3, 2> r_W{};  // sole origins relative to the base, world axes
  double z_min = 1e300;
  for (int f = 0; f < 2; ++f) {
    r_W[f] = R_WB * X_BSole[f].p;
    for (int k = 0; k < 4; ++k) {
      const Vec3 corner_B = X_BSole[f].act(model::foot_corner(static_cast<model::Foot>(f), k));
      z_min = std::min(z_min, (R_WB * corner_B).z());
    }
  }
  const Vec3 mid = 0.5 * (r_W[0] + r_W[1]);
  p_WB_ = Vec3(config_.initial_xy_m.x() - mid.x(), config_.initial_xy_m.y() - mid.y(), -z_min);
  for (int f = 0; f < 2; ++f) anchor_W_[f] = p_WB_ + r_W[f];
}

// The feet's wrenches and contact states from the F/T readings: p_BContact, the contact point
// below each sole origin (base frame); was, is: in contact before and after this tick.
void Estimator::foot_wrenches(const Mat3& R_WB, const std::array<model::Se3, 2>& X_BSole,
                              std::array<Vec3, 2>& p_BContact, std::array<bool, 2>& was,
                              std::array<bool, 2>& is) noexcept {
  const Vec3 g_B = R_WB.transpose() * model_.gravity_W;
  for (int f = 0; f < 2; ++f) {
    FootEstimate& foot = state_.feet[f];
    const model::Se3& X_BS = model::frame_pose(data_B_, kFtFrames[f]);
    // The load's weight, base axes, about S (what the F/T of a free foot reads).
    const FtWrench load_B = load_weight_wrench(load_[f].mass_kg, X_BS.R * load_[f].p_SCom, g_B);
    const Vec3 force_B = X_BS.R * ft_force_S_[f] - load_B.force_N;
    const Vec3 torque_S_B = X_BS.R * ft_torque_S_[f] - load_B.torque_Nm;  // about S
    p_BContact[f] = X_BSole[f].act(Vec3(0.0, 0.0, -model::kSoleAboveContactPlane_m));
    const Vec3 torque_B = torque_S_B + (X_BS.p - p_BContact[f]).cross(force_B);
    const Vec3 force_sole = X_BSole[f].R.transpose() * force_B;
    const Vec3 torque_sole = X_BSole[f].R.transpose() * torque_B;
    foot.force_W = R_WB * force_B;
    foot.torque_W = R_WB * torque_B;
    foot.normal_force_N = force_sole.z();
    was[f] = foot.in_contact;
    is[f] = was[f] ? foot.normal_force_N > config_.contact_off_N
                   : foot.normal_force_N > config_.contact_on_N;
    foot.in_contact = is[f];
    if (is[f]) {
      foot.cop_sole = Eigen::Vector2d(-torque_sole.y(), torque_sole.x()) / foot.normal_force_N;
    } else {
      foot.cop_sole.setZero();
    }
  }
}

void Estimator::angular_velocity_from_contacts(const Mat3& R_WB,
                                               const std::array<Vec3, 2>& omega_BSole_B,
                                               const std::array<bool, 2>& is,
                                               Vec3& omega_WB) const noexcept {
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (int f = 0; f < 2; ++f) {
    if (!is[f]) continue;
    const double w = std::max(state_.feet[f].normal_force_N, 1.0);
    sum += w * (-(R_WB * omega_BSole_B[f]));
    weight += w;
  }
  if (weight > 0.0 && (config_.angular_velocity_from_contacts || state_.base_from_feet)) {
    omega_WB = sum / weight;
  }
}

// Legged odometry: the base position from the feet in contact, their anchors.
void Estimator::odometry(const Mat3& R_WB, const std::array<model::Se3, 2>& X_BSole,
                         const std::array<bool, 2>& was, const std::array<bool, 2>& is) noexcept {
  const double dt = config_.period_s;
  // The primary foot of the previous tick gives this tick's estimate: its anchor seen through
  // this tick's kinematics. With no foot in contact the base coasts.
  int from = primary_;
  if (from < 0 || !was[from]) from = was[0] ? 0 : (was[1] ? 1 : -1);
  const Vec3 p_now =
      from >= 0 ? Vec3(anchor_W_[from] - R_WB * X_BSole[from].p) : Vec3(p_WB_ + v_WB_ * dt);
  // This tick's primary: the foot in contact that carries more, switching only when the other
  // carries 20% more. Every other foot in contact is re-anchored where p_now puts it, every
  // tick: a lightly loaded foot that rolls on an edge never pulls the base along, and becoming
  // primary later costs no jump.
  int next = primary_;
  if (next < 0 || !is[next]) next = is[0] ? 0 : (is[1] ? 1 : -1);
  if (next >= 0 && is[1 - next] &&
      state_.feet[1 - next].normal_force_N > 1.2 * state_.feet[next].normal_force_N) {
    next = 1 - next;
  }
  for (int f = 0; f < 2; ++f) {
    const bool keep = f == next && f == from;  // the primary stays: its anchor holds
    if (is[f] && !keep) anchor_W_[f] = p_now + R_WB * X_BSole[f].p;
  }
  primary_ = next;
  p_WB_ = p_now;
}

void Estimator::linear_velocity_from_contacts(const Mat3& R_WB,
                                              const std::array<model::Se3, 2>& X_BSole,
                                              const std::array<Vec3, 2>& pdot_BSole,
                                              const std::array<bool, 2>& is,
                                              const Vec3& omega_WB) noexcept {
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (int f = 0; f < 2; ++f) {
    if (!is[f]) continue;
    const double w = std::max(state_.feet[f].normal_force_N, 1.0);
    sum += w * (-omega_WB.cross(R_WB * X_BSole[f].p) - R_WB * pdot_BSole[f]);
    weight += w;
  }
  if (weight > 0.0) v_WB_ = sum / weight;
}

// The contact plane's height, the feet's CoPs and anchors (those in the air: where they are).
void Estimator::contact_plane(const model::Data& data, const Mat3& R_WB,
                              const std::array<Vec3, 2>& p_BContact,
                              const std::array<bool, 2>& is) noexcept {
  double plane_sum = 0.0, force_sum = 0.0;
  int n_contact = 0;
  Vec3 cop_sum = Vec3::Zero();
  for (int f = 0; f < 2; ++f) {
    FootEstimate& foot = state_.feet[f];
    const model::Se3& X_WSole =
        model::frame_pose(data, model::sole_frame(static_cast<model::Foot>(f)));
    const Vec3 p_WContact = p_WB_ + R_WB * p_BContact[f];
    foot.cop_W = p_WContact + X_WSole.R * Vec3(foot.cop_sole.x(), foot.cop_sole.y(), 0.0);
    if (is[f]) {
      foot.anchor_W = anchor_W_[f];
      plane_sum += p_WContact.z();
      force_sum += foot.normal_force_N;
      cop_sum += foot.normal_force_N * foot.cop_W;
      ++n_contact;
    } else {
      foot.anchor_W = X_WSole.p;
    }
  }
  if (n_contact > 0) plane_z_ = plane_sum / static_cast<double>(n_contact);
  state_.cop_W = n_contact > 0 ? Vec3(cop_sum / force_sum)
                               : Vec3(state_.p_WCom.x(), state_.p_WCom.y(), plane_z_);
}

// The base orientation: from the IMU's filter, or without the IMU (once ready) the fixed-foot
// assumption: the orientation anchor of the holding foot through the kinematics (with no foot in
// contact, the last orientation). The holding foot is the primary foot when the IMU went, for as
// long as it stays in contact: switching with the primary's load hysteresis would hand the anchor
// to a lightly loaded foot as it rocks, and the error would ratchet (docs/decisions.md).
Eigen::Quaterniond Estimator::base_orientation(const Eigen::Quaterniond& q_BI,
                                               const std::array<model::Se3, 2>& X_BSole) noexcept {
  state_.base_from_feet = state_.ready && !imu_sample_good_;
  if (!state_.base_from_feet) {
    held_by_ = -1;
  } else if (held_by_ < 0 || !state_.feet[held_by_].in_contact) {
    held_by_ = primary_ >= 0 && state_.feet[primary_].in_contact
                   ? primary_
                   : (state_.feet[0].in_contact ? 0 : (state_.feet[1].in_contact ? 1 : -1));
  }
  Eigen::Quaterniond q_WB = q_WI_ * q_BI.conjugate();
  if (state_.base_from_feet) {
    q_WB = Eigen::Quaterniond(
        held_by_ >= 0 ? Mat3(anchor_R_W_[held_by_] * X_BSole[held_by_].R.transpose()) : R_WB_last_);
  }
  q_WB.normalize();
  if (q_WB.w() < 0.0) q_WB.coeffs() = -q_WB.coeffs();
  R_WB_last_ = q_WB.toRotationMatrix();
  return q_WB;
}

void Estimator::update(const SensorState& sensors, model::Data& data) noexcept {
  accept_inputs(sensors);
  constexpr int kNj = model::kNumJoints;

  // Kinematics relative to the base: base at the identity, joints moving.
  model::ConfigVector q = model::neutral_configuration();
  q.tail<kNj>() = q_joints_;
  model::VelocityVector v = model::VelocityVector::Zero();
  v.tail<kNj>() = qdot_filtered_;
  model::forward_kinematics(model_, data_B_, q, v);
  const model::Se3& X_BI = model::frame_pose(data_B_, model::Frame::kImu);
  std::array<model::Se3, 2> X_BSole{};
  std::array<Vec3, 2> pdot_BSole{};     // sole origins' velocity relative to the base, base axes
  std::array<Vec3, 2> omega_BSole_B{};  // soles' angular velocity relative to the base, base axes
  for (int f = 0; f < 2; ++f) {
    const model::Frame sole = model::sole_frame(static_cast<model::Foot>(f));
    X_BSole[f] = model::frame_pose(data_B_, sole);
    const model::Vec6 v_BSole = model::frame_velocity(model_, data_B_, sole);
    pdot_BSole[f] = v_BSole.head<3>();
    omega_BSole_B[f] = v_BSole.tail<3>();
  }
  const Vec3 omega_BI_B = model::frame_velocity(model_, data_B_, model::Frame::kImu).tail<3>();

  // Orientation and angular velocity.
  const bool was_ready = state_.ready;
  const Eigen::Quaterniond q_BI(X_BI.R);
  update_orientation(q_BI,
                     Eigen::Quaterniond(X_BSole[static_cast<int>(config_.initial_heading_foot)].R));
  const Eigen::Quaterniond q_WB = base_orientation(q_BI, X_BSole);
  const Mat3 R_WB = q_WB.toRotationMatrix();
  const int held_by = held_by_;
  const Mat3 R_WI = q_WI_.toRotationMatrix();
  Vec3 omega_WB = R_WI * gyro_filtered_ - R_WB * omega_BI_B;

  // Foot wrenches about the contact point below each sole origin, and contact hysteresis.
  std::array<bool, 2> was{}, is{};
  std::array<Vec3, 2> p_BContact{};
  foot_wrenches(R_WB, X_BSole, p_BContact, was, is);

  // Base angular velocity: with a foot in contact, from the contact constraint (the sole does not
  // turn: omega_WB = -R_WB omega_BSole), weighted by the feet's normal forces so that a lightly
  // loaded foot that starts to roll counts little. The gyro (bias from the start-up window) only
  // in flight: a bias estimated while the robot still moves would otherwise turn into a steady
  // drift of the posture.
  angular_velocity_from_contacts(R_WB, omega_BSole_B, is, omega_WB);

  // Base position: initial pose until ready, then legged odometry.
  if (!state_.ready || !was_ready) {
    initialise_pose(R_WB, X_BSole);
  } else {
    odometry(R_WB, X_BSole, was, is);
  }

  // Orientation anchors: each foot in contact where the estimate puts it, except the foot that
  // holds the base while the IMU is out.
  for (int f = 0; f < 2; ++f) {
    if (is[f] && f != held_by) {
      anchor_R_W_[f] = R_WB * X_BSole[f].R;
    }
  }

  // Base linear velocity: contact constraint of the feet in contact, else the last one.
  linear_velocity_from_contacts(R_WB, X_BSole, pdot_BSole, is, omega_WB);

  // Full state, and the kinematics and centroidal quantities the controller reuses.
  q.head<3>() = p_WB_;
  q.segment<4>(3) = q_WB.coeffs();
  v.head<3>() = v_WB_;
  v.segment<3>(3) = omega_WB;
  state_.q = q;
  state_.v = v;
  model::forward_kinematics(model_, data, q, v);
  model::centroidal_map(model_, data);
  model::centroidal_bias(model_, data);
  state_.p_WCom = data.p_WCom;
  state_.v_WCom = data.v_WCom;

  // Contact plane, CoPs, anchors of the feet in the air.
  contact_plane(data, R_WB, p_BContact, is);

  // LIP quantities.
  state_.com_height_m = std::max(state_.p_WCom.z() - plane_z_, config_.min_com_height_m);
  state_.omega0 = std::sqrt(-model_.gravity_W.z() / state_.com_height_m);
  state_.icp_W = state_.p_WCom.head<2>() + state_.v_WCom.head<2>() / state_.omega0;
}

}  // namespace icub::control
