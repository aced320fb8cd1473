#include "hil/sil/virtual_boards.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace icub::hil {

using firmware_if::CanFrame;
using firmware_if::ControlMode;
using firmware_if::Message;
using firmware_if::MessageKind;

namespace {

// The tick of now_s at the control rate, and whether a stream at hz with a phase (ticks) is
// due in it.
long long tick_of(double now_s, double rate_hz) noexcept { return std::llround(now_s * rate_hz); }

bool due(long long tick, double control_hz, double stream_hz, int phase) noexcept {
  if (stream_hz <= 0.0) return false;
  const long long every = std::max(1LL, std::llround(control_hz / stream_hz));
  return (tick - phase) % every == 0;
}

// Polling commands addressed to `address` (or broadcast) in the frames of one receive call:
// calls on(m) for each.
template <typename On>
void each_message(firmware_if::CanTransport& port, std::span<CanFrame> rx, On&& on) noexcept {
  for (;;) {
    const int n = port.receive(rx);
    for (int i = 0; i < n; ++i) {
      Message m;
      if (firmware_if::decode(rx[static_cast<std::size_t>(i)], m) == firmware_if::DecodeStatus::kOk)
        on(m);
    }
    if (n < static_cast<int>(rx.size())) break;
  }
}

// Minimum-jerk profile over tau in [0, 1]: position fraction and its rate (per unit tau). Its
// peak rate is 1.875 at tau = 0.5.
constexpr double kMinJerkPeakRate = 1.875;
double min_jerk(double tau) noexcept {
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}
double min_jerk_rate(double tau) noexcept {
  const double u = tau * (1.0 - tau);
  return 30.0 * u * u;
}

bool for_me(const Message& m, std::uint8_t address) noexcept {
  return m.source == firmware_if::kHostAddress &&
         (m.destination == address || m.destination == firmware_if::kBroadcastAddress);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Joint board.

VirtualJointBoard::VirtualJointBoard(const firmware_if::BoardConfig& config,
                                     firmware_if::CanTransport& port, double control_rate_hz,
                                     double torque_limit_Nm, const VirtualBoardParams& params)
    : config_(config),
      port_(&port),
      period_s_(1.0 / control_rate_hz),
      limit_Nm_(torque_limit_Nm),
      integral_limit_Nm_(std::min(params.position_integral_limit_Nm, torque_limit_Nm)),
      params_(params) {
  if (!std::isfinite(params.position_ki_Nmpradps) || params.position_ki_Nmpradps < 0.0) {
    throw std::invalid_argument(
        "VirtualBoardParams.position_ki_Nmpradps: expected a finite gain >= 0, N m/(rad s)");
  }
  if (!std::isfinite(params.position_integral_limit_Nm) ||
      params.position_integral_limit_Nm < 0.0) {
    throw std::invalid_argument(
        "VirtualBoardParams.position_integral_limit_Nm: expected a finite limit >= 0, N m");
  }
}

void VirtualJointBoard::hold_here(double integral_Nm) noexcept {
  ref_rad_ = q_last_rad_;
  ref_rate_radps_ = 0.0;
  move_duration_s_ = 0.0;
  integral_Nm_ = std::clamp(integral_Nm, -integral_limit_Nm_, integral_limit_Nm_);
}

void VirtualJointBoard::enter_mode(double now_s, ControlMode mode) noexcept {
  // From torque to position the hold starts from the torque applied until now: bumpless.
  const bool bumpless = mode_ == ControlMode::kTorque && mode == ControlMode::kPosition;
  mode_ = mode;
  hold_here(bumpless ? setpoint_Nm_ : 0.0);
  status_changed(now_s);
}

void VirtualJointBoard::expire(double now_s) noexcept {
  fault_word_ |= firmware_if::kJointFaultSetpointExpired;
  status_changed(now_s);
  if (running_ && mode_ == ControlMode::kTorque) enter_mode(now_s, ControlMode::kPosition);
}

void VirtualJointBoard::start_move(double now_s, double target_rad, double speed_radps) noexcept {
  // From the reference as it is now (a move may interrupt another), peak speed = speed_radps.
  move_from_rad_ = ref_rad_;
  move_to_rad_ = target_rad;
  move_start_s_ = now_s;
  move_duration_s_ = kMinJerkPeakRate * std::abs(target_rad - ref_rad_) / speed_radps;
  if (!(move_duration_s_ > 0.0)) {
    ref_rad_ = target_rad;
    move_duration_s_ = 0.0;
  }
}

void VirtualJointBoard::advance_reference(double now_s) noexcept {
  if (!(move_duration_s_ > 0.0)) return;
  const double tau = (now_s - move_start_s_) / move_duration_s_;
  if (tau >= 1.0) {
    ref_rad_ = move_to_rad_;
    ref_rate_radps_ = 0.0;
    move_duration_s_ = 0.0;
    return;
  }
  const double t = std::max(tau, 0.0);
  const double delta = move_to_rad_ - move_from_rad_;
  ref_rad_ = move_from_rad_ + delta * min_jerk(t);
  ref_rate_radps_ = delta * min_jerk_rate(t) / move_duration_s_;
}

void VirtualJointBoard::send_frame(const CanFrame& f) noexcept {
  // A refused frame is counted in the port's tx_dropped; a board does not retry.
  if (!silent_) (void)port_->send({&f, 1});
}

void VirtualJointBoard::status_changed(double) noexcept { status_pending_ = true; }

void VirtualJointBoard::reset() noexcept {
  mode_ = ControlMode::kIdle;
  pwm_ = running_ = false;
  policy_ = fault_word_ = 0;
  setpoint_Nm_ = 0.0;
  last_setpoint_s_ = -1.0;
  status_pending_ = false;
  hold_here();
}

void VirtualJointBoard::inject_fault(std::uint32_t bits) noexcept {
  if ((bits & firmware_if::kJointFaultSetpointExpired) != 0) expire(last_setpoint_s_);
  fault_word_ |= bits;
  if ((bits & ~static_cast<std::uint32_t>(firmware_if::kJointFaultSetpointExpired)) != 0) {
    mode_ = ControlMode::kHwFault;
    running_ = false;
  }
  status_pending_ = true;
}

void VirtualJointBoard::receive(double now_s) noexcept {
  if (silent_) {
    CanFrame sink[8];
    while (port_->receive(sink) > 0) {
    }
    return;
  }
  const std::uint8_t a = config_.address;
  each_message(*port_, rx_, [&](const Message& m) {
    if (m.kind == MessageKind::kTorqueSetpoints) {
      // Position mode stores them (with their time) for a switch to torque mode without a jump.
      const bool torque = mode_ == ControlMode::kTorque;
      if (running_ && (torque || mode_ == ControlMode::kPosition)) {
        setpoint_Nm_ =
            std::clamp(m.setpoint_Nm[static_cast<std::size_t>(a - 1)], -limit_Nm_, limit_Nm_);
        last_setpoint_s_ = now_s;
        ++(torque ? setpoints_ : stored_setpoints_);
      }
      return;
    }
    if (!for_me(m, a)) return;
    switch (m.kind) {
      case MessageKind::kGetFirmwareVersion: {
        firmware_if::FirmwareVersion v = params_.firmware;
        v.protocol_compatible = m.firmware.protocol_major == params_.firmware.protocol_major;
        send_frame(firmware_if::encode_firmware_version_reply(a, v));
        break;
      }
      case MessageKind::kGetControlMode:
        send_frame(firmware_if::encode_control_mode_reply(a, mode_));
        break;
      case MessageKind::kSetControlMode:
        if (mode_ == ControlMode::kHwFault) break;  // cleared only by IDLE then RUN
        // The watchdog's hold is kept until CONTROLLER_IDLE: a host that lost its setpoints
        // cannot take the joint back in torque mode.
        if ((fault_word_ & firmware_if::kJointFaultSetpointExpired) != 0) break;
        if (m.control_mode != mode_) enter_mode(now_s, m.control_mode);
        break;
      case MessageKind::kPositionMove:
        if (mode_ == ControlMode::kPosition && running_)
          start_move(now_s, m.position_rad, m.velocity_radps);
        break;
      case MessageKind::kSetBroadcastPolicy:
        policy_ = m.broadcast_mask;
        break;
      case MessageKind::kEnablePwmPad:
        pwm_ = true;
        break;
      case MessageKind::kDisablePwmPad:
        pwm_ = running_ = false;
        break;
      case MessageKind::kControllerRun:
        if (!pwm_) break;
        if (mode_ == ControlMode::kHwFault) break;
        if (!running_) hold_here();  // the loop starts from where the joint is
        running_ = true;
        last_setpoint_s_ = now_s;  // the watchdog starts now
        break;
      case MessageKind::kControllerIdle:
        running_ = false;
        if (mode_ == ControlMode::kHwFault || fault_word_ != 0) {
          mode_ = ControlMode::kIdle;
          fault_word_ = 0;
          status_changed(now_s);
        }
        break;
      default:
        break;
    }
  });
  advance_reference(now_s);
  // The setpoint watchdog (torque mode only: position mode needs no setpoints).
  if (running_ && mode_ == ControlMode::kTorque &&
      now_s - last_setpoint_s_ > config_.joint.watchdog_s + 1e-9) {
    expire(now_s);
  }
}

double VirtualJointBoard::torque_Nm(double q_rad, double qdot_radps) const noexcept {
  if (silent_ || !running_ || !pwm_) return 0.0;
  switch (mode_) {
    case ControlMode::kTorque:
      return setpoint_Nm_;
    case ControlMode::kPosition: {
      const double tau = params_.position_kp_Nmprad * (ref_rad_ - q_rad) -
                         params_.position_kd_Nmsprad * (qdot_radps - ref_rate_radps_) +
                         integral_Nm_;
      return std::clamp(tau, -limit_Nm_, limit_Nm_);
    }
    default:
      return 0.0;
  }
}

double VirtualJointBoard::control(double q_rad, double qdot_radps) noexcept {
  const double tau = torque_Nm(q_rad, qdot_radps);
  const bool holding = mode_ == ControlMode::kPosition && running_ && pwm_ && !silent_;
  if (holding && params_.position_ki_Nmpradps > 0.0) {
    const double lim = integral_limit_Nm_;
    integral_Nm_ = std::clamp(
        integral_Nm_ + params_.position_ki_Nmpradps * (ref_rad_ - q_rad) * period_s_, -lim, lim);
  }
  return tau;
}

void VirtualJointBoard::send(double now_s, double q_rad, double qdot_radps,
                             double tau_Nm) noexcept {
  q_last_rad_ = q_rad;
  if (silent_) return;
  const long long tick = tick_of(now_s, 1.0 / period_s_);
  const double rate = 1.0 / period_s_;
  const std::uint8_t a = config_.address;
  if ((policy_ & firmware_if::kBroadcastFeedback) != 0 &&
      due(tick, rate, config_.joint.feedback_hz, 0)) {
    const double q_reported =
        std::isnan(position_value_rad_) ? q_rad + position_offset_rad_ : position_value_rad_;
    send_frame(firmware_if::encode_joint_feedback(a, tau_Nm, qdot_radps, q_reported));
  }
  if ((policy_ & firmware_if::kBroadcastStatus) == 0) return;
  const bool periodic = due(tick, rate, config_.joint.status_hz, 7 * a);
  const double min_gap =
      config_.joint.status_sporadic_max_hz > 0.0 ? 1.0 / config_.joint.status_sporadic_max_hz : 1e9;
  const bool sporadic = status_pending_ && now_s - last_sporadic_s_ >= min_gap - 1e-9;
  if (periodic || sporadic) {
    send_frame(firmware_if::encode_joint_status(a, mode_, 0, 0, fault_word_));
    if (sporadic && !periodic) last_sporadic_s_ = now_s;
    status_pending_ = false;
  }
}

// ---------------------------------------------------------------------------------------------
// Strain and inertial boards: answer the version, take a broadcast policy, stream.

VirtualSensorBoard::VirtualSensorBoard(const firmware_if::BoardConfig& config,
                                       firmware_if::CanTransport& port, double control_rate_hz,
                                       const VirtualBoardParams& params)
    : config_(config), port_(&port), control_rate_hz_(control_rate_hz), params_(params) {}

bool VirtualSensorBoard::due_now(double now_s, double stream_hz) const noexcept {
  return due(tick_of(now_s, control_rate_hz_), control_rate_hz_, stream_hz, 0);
}

void VirtualSensorBoard::receive(double) noexcept {
  if (silent_) {
    while (port_->receive(rx_) > 0) {
    }
    return;
  }
  const std::uint8_t a = config_.address;
  each_message(*port_, rx_, [&](const Message& m) {
    if (!for_me(m, a)) return;
    if (m.kind == MessageKind::kGetFirmwareVersion) {
      firmware_if::FirmwareVersion v = params_.firmware;
      v.protocol_compatible = m.firmware.protocol_major == params_.firmware.protocol_major;
      send_frame(firmware_if::encode_firmware_version_reply(a, v));
    } else if (m.kind == MessageKind::kSetBroadcastPolicy) {
      policy_ = m.broadcast_mask;
    }
  });
}

void VirtualSensorBoard::send(double now_s, const sim::FtReading& r) noexcept {
  if (silent_ || !due_now(now_s, config_.strain.rate_hz)) return;
  const std::uint8_t a = config_.address;
  const bool spike = spike_frames_ > 0;
  if (spike) --spike_frames_;
  const model::Vec3 f = spike ? model::Vec3(r.force_N + spike_force_N_) : r.force_N;
  const model::Vec3 t = spike ? model::Vec3(r.torque_Nm + spike_torque_Nm_) : r.torque_Nm;
  if ((policy_ & (1u << firmware_if::kTypeFtForce)) != 0) {
    send_frame(
        firmware_if::encode_ft(a, false, {f.x(), f.y(), f.z()}, config_.strain.force_full_scale_N));
  }
  if ((policy_ & (1u << firmware_if::kTypeFtTorque)) != 0) {
    send_frame(firmware_if::encode_ft(a, true, {t.x(), t.y(), t.z()},
                                      config_.strain.torque_full_scale_Nm));
  }
}

void VirtualSensorBoard::send(double now_s, const sim::ImuReading& r) noexcept {
  if (silent_) return;
  const std::uint8_t a = config_.address;
  const firmware_if::InertialBoardConfig& c = config_.inertial;
  if ((policy_ & (1u << firmware_if::kTypeImuQuaternion)) != 0 && due_now(now_s, c.quaternion_hz)) {
    const Eigen::Vector4d& q = r.orientation_xyzw;
    send_frame(firmware_if::encode_imu_quaternion(a, {q.w(), q.x(), q.y(), q.z()}));
  }
  if ((policy_ & (1u << firmware_if::kTypeImuGyro)) != 0 && due_now(now_s, c.gyro_hz)) {
    const model::Vec3& w = r.angular_velocity_radps;
    send_frame(firmware_if::encode_imu_vector(a, false, {w.x(), w.y(), w.z()}));
  }
  if ((policy_ & (1u << firmware_if::kTypeImuAccelerometer)) != 0 &&
      due_now(now_s, c.accelerometer_hz)) {
    const model::Vec3& acc = r.linear_acceleration_mps2;
    send_frame(firmware_if::encode_imu_vector(a, true, {acc.x(), acc.y(), acc.z()}));
  }
}

// ---------------------------------------------------------------------------------------------
// The set.

int VirtualBoardSet::board_count(const firmware_if::Topology& topology) noexcept {
  int n = 0;
  for (const firmware_if::BusConfig& b : topology.buses) n += static_cast<int>(b.boards.size());
  return n;
}

VirtualBoardSet::VirtualBoardSet(const firmware_if::Topology& topology,
                                 std::span<firmware_if::CanTransport* const> ports,
                                 const model::Model& model, const VirtualBoardParams& params) {
  if (static_cast<int>(ports.size()) != board_count(topology)) {
    throw std::invalid_argument("VirtualBoardSet: " + std::to_string(ports.size()) +
                                " transports for the " + std::to_string(board_count(topology)) +
                                " boards of " + topology.source);
  }
  joint_index_.fill(-1);
  joints_.reserve(model::kNumJoints);
  strain_.reserve(2);
  std::size_t k = 0;
  for (std::size_t b = 0; b < topology.buses.size(); ++b) {
    for (const firmware_if::BoardConfig& c : topology.buses[b].boards) {
      firmware_if::CanTransport& port = *ports[k++];
      switch (c.kind) {
        case firmware_if::BoardKind::kJoint:
          joint_index_[static_cast<std::size_t>(c.joint.joint)] = static_cast<int>(joints_.size());
          joints_.emplace_back(c, port, topology.control_rate_hz,
                               model.torque_limit_Nm[c.joint.joint], params);
          break;
        case firmware_if::BoardKind::kStrain:
          strain_.emplace_back(c, port, topology.control_rate_hz, params);
          break;
        case firmware_if::BoardKind::kInertial:
          imu_.emplace_back(c, port, topology.control_rate_hz, params);
          break;
      }
    }
  }
  // Left foot first (model::Foot order).
  if (strain_.size() == 2 &&
      strain_[0].config().strain.sensor == firmware_if::Sensor::kRightFootFt) {
    std::swap(strain_[0], strain_[1]);
  }
  if (strain_.size() != 2 || imu_.size() != 1) {
    throw std::invalid_argument(
        "VirtualBoardSet: the topology needs two foot F/T boards and one IMU board");
  }
}

void VirtualBoardSet::send(double now_s, const sim::SensorReadings& r) noexcept {
  for (int j = 0; j < model::kNumJoints; ++j) {
    joint_board(j).send(now_s, r.joint_position_rad[j], r.joint_velocity_radps[j],
                        r.joint_torque_Nm[j]);
  }
  for (int f = 0; f < 2; ++f)
    strain_[static_cast<std::size_t>(f)].send(now_s, r.foot_ft[static_cast<std::size_t>(f)]);
  imu_.front().send(now_s, r.imu);
}

void VirtualBoardSet::receive(double now_s) noexcept {
  for (VirtualJointBoard& b : joints_) b.receive(now_s);
  for (VirtualSensorBoard& b : strain_) b.receive(now_s);
  imu_.front().receive(now_s);
}

const model::JointVector& VirtualBoardSet::torque_command(const model::JointVector& q,
                                                          const model::JointVector& qdot) noexcept {
  for (int j = 0; j < model::kNumJoints; ++j) tau_[j] = joint_board(j).control(q[j], qdot[j]);
  return tau_;
}

}  // namespace icub::hil
