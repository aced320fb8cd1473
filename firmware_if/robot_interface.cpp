#include "firmware_if/robot_interface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace icub::firmware_if {
namespace {

// Startup stages.
enum : int {
  kStageFirmware,  // GET_FIRMWARE_VERSION -> a compatible reply from every board
  kStagePolicy,    // SET_BCAST_POLICY to every board (no reply in the protocol)
  kStageMode,      // SET_CONTROL_MODE + GET_CONTROL_MODE -> joint_mode, joint boards
  kStageRun,       // ENABLE_PWM_PAD + CONTROLLER_RUN, joint boards (no reply)
  kStageStreams,   // every board's periodic frames seen
  kStageStartupDone,
};
// Shutdown stages.
enum : int {
  kStagePosition,   // SET_CONTROL_MODE position + GET_CONTROL_MODE -> position
  kStageSupported,  // waiting for the robot to be supported
  kStageShutdownDone,
};

std::uint32_t broadcast_mask(BoardKind kind) noexcept {
  switch (kind) {
    case BoardKind::kJoint:
      return kBroadcastFeedback | kBroadcastStatus;
    case BoardKind::kStrain:
      return (1u << kTypeFtForce) | (1u << kTypeFtTorque);
    case BoardKind::kInertial:
      return (1u << kTypeImuQuaternion) | (1u << kTypeImuGyro) | (1u << kTypeImuAccelerometer);
  }
  return 0;
}

bool fresh(double t, double now, double allowance) noexcept {
  return t >= 0.0 && now - t <= allowance;
}

// The longest gap in a board's streams that is not silence: the topology's periods, one frame
// interval (the slowest stream's) and half a period of jitter (frames keep their place in the
// period within a few frames' wire time, so that S lost frames in a row ride through and S + 1
// do not).
double silence_allowance_s(const Topology& t, const BoardConfig& c, double period_s) noexcept {
  const double jitter = 0.5 * period_s;
  switch (c.kind) {
    case BoardKind::kJoint:
      return t.silent_after_periods * period_s + 1.0 / c.joint.feedback_hz + jitter;
    case BoardKind::kStrain:
      return t.stale_after_periods * period_s + 1.0 / c.strain.rate_hz + jitter;
    case BoardKind::kInertial: {
      const InertialBoardConfig& ic = c.inertial;
      return t.stale_after_periods * period_s +
             1.0 / std::min({ic.quaternion_hz, ic.gyro_hz, ic.accelerometer_hz}) + jitter;
    }
  }
  return 0.0;
}

}  // namespace

CanFrame RobotInterface::set_torque_mode(const Board& b) noexcept {
  return encode_set_control_mode(b.config->address, ControlMode::kTorque);
}
CanFrame RobotInterface::set_position_mode(const Board& b) noexcept {
  return encode_set_control_mode(b.config->address, ControlMode::kPosition);
}

RobotInterface::RobotInterface(const Topology& topology, std::span<CanTransport* const> buses,
                               const StartupConfig& startup, const PlausibilityConfig& plausibility)
    : topology_(topology),
      buses_(buses.begin(), buses.end()),
      startup_(startup),
      plausibility_(plausibility) {
  if (buses_.size() != topology_.buses.size()) {
    throw std::invalid_argument("RobotInterface: " + std::to_string(buses_.size()) +
                                " transports for the " + std::to_string(topology_.buses.size()) +
                                " buses of " + topology_.source);
  }
  for (std::size_t i = 0; i < buses_.size(); ++i) {
    if (buses_[i] == nullptr) {
      throw std::invalid_argument("RobotInterface: no transport for bus '" +
                                  topology_.buses[i].name + "'");
    }
  }
  // Named as the robot configuration file does (startup.interface.*).
  config::check_fields("startup.interface", startup);
  const PlausibilityConfig& p = plausibility;
  auto require = [](bool ok, const char* field, const char* expected) {
    if (!ok) {
      throw std::invalid_argument(std::string("RobotInterface: PlausibilityConfig.") + field +
                                  ": expected " + expected);
    }
  };
  require(std::isfinite(p.joint_limit_margin_rad) && p.joint_limit_margin_rad >= 0.0,
          "joint_limit_margin_rad", ">= 0 (rad)");
  require(std::isfinite(p.max_joint_speed_radps) && p.max_joint_speed_radps > 0.0,
          "max_joint_speed_radps", "> 0 (rad/s)");
  require(std::isfinite(p.max_velocity_mismatch_radps) && p.max_velocity_mismatch_radps > 0.0,
          "max_velocity_mismatch_radps", "> 0 (rad/s)");
  require(std::isfinite(p.ft_max_force_step_N) && p.ft_max_force_step_N > 0.0,
          "ft_max_force_step_N", "> 0 (N)");
  require(std::isfinite(p.ft_max_torque_step_Nm) && p.ft_max_torque_step_Nm > 0.0,
          "ft_max_torque_step_Nm", "> 0 (N m)");
  require(std::isfinite(p.ft_full_scale_fraction) && p.ft_full_scale_fraction > 0.0 &&
              p.ft_full_scale_fraction <= 1.0,
          "ft_full_scale_fraction", "in (0, 1]");
  require(std::isfinite(p.backlog_after_periods) && p.backlog_after_periods >= 1.0,
          "backlog_after_periods", ">= 1 (periods)");
  period_s_ = 1.0 / topology_.control_rate_hz;
  joint_board_.fill(-1);
  sensor_board_.fill(-1);
  for (std::size_t b = 0; b < topology_.buses.size(); ++b) {
    first_board_.push_back(static_cast<int>(boards_.size()));
    const BusConfig& bus = topology_.buses[b];
    for (std::size_t k = 0; k < bus.boards.size(); ++k) {
      Board x;
      x.bus = static_cast<int>(b);
      x.index = static_cast<int>(k);
      x.config = &bus.boards[k];
      const int i = static_cast<int>(boards_.size());
      x.silence_allowance_s = silence_allowance_s(topology_, *x.config, period_s_);
      if (x.config->kind == BoardKind::kJoint) {
        joint_board_[static_cast<std::size_t>(x.config->joint.joint)] = i;
      } else {
        const int s = x.config->kind == BoardKind::kInertial
                          ? static_cast<int>(Sensor::kImu)
                          : static_cast<int>(x.config->strain.sensor);
        sensor_board_[static_cast<std::size_t>(s)] = i;
      }
      boards_.push_back(x);
    }
  }
  first_board_.push_back(static_cast<int>(boards_.size()));
  counters_.resize(buses_.size());
  // Each bus's setpoint words: which joint word address-1 carries, and its limit.
  const model::Model& M = model::icub_model();
  q_min_rad_ = M.q_lower_rad.array() - p.joint_limit_margin_rad;
  q_max_rad_ = M.q_upper_rad.array() + p.joint_limit_margin_rad;
  setpoint_words_.resize(buses_.size());
  for (const Board& b : boards_) {
    if (b.config->kind != BoardKind::kJoint) continue;
    SetpointWords& words = setpoint_words_[static_cast<std::size_t>(b.bus)];
    const auto w = static_cast<std::size_t>(b.config->address - 1);
    words.joint[w] = b.config->joint.joint;
    words.limit_Nm[w] = M.torque_limit_Nm[b.config->joint.joint];
    words.any = true;
  }
}

const BoardHealth& RobotInterface::health(int bus, int board) const noexcept {
  return boards_[static_cast<std::size_t>(first_board_[static_cast<std::size_t>(bus)] + board)]
      .health;
}

const BusCounters& RobotInterface::counters(int bus) const noexcept {
  return counters_[static_cast<std::size_t>(bus)];
}

RobotInterface::Board* RobotInterface::board_at(int bus, std::uint8_t address) noexcept {
  const int end = first_board_[static_cast<std::size_t>(bus) + 1];
  for (int i = first_board_[static_cast<std::size_t>(bus)]; i < end; ++i) {
    if (boards_[static_cast<std::size_t>(i)].config->address == address)
      return &boards_[static_cast<std::size_t>(i)];
  }
  return nullptr;
}

void RobotInterface::send(int bus, const CanFrame& frame) noexcept {
  if (buses_[static_cast<std::size_t>(bus)]->send({&frame, 1}) != 1) {
    ++counters_[static_cast<std::size_t>(bus)].send_failures;
  }
}

// A joint board's feedback, kept when plausible: within the joint's limits, no faster than any
// joint moves, its speed consistent with its position change.
void RobotInterface::take_joint_feedback(Board& b, BusCounters& c, const Message& m,
                                         double t_s) noexcept {
  check_gap(b, b.feedback_s, t_s);
  b.feedback_s = t_s;  // the board talks, whatever it says
  b.stream_read_s[0] = read_s_;
  const int j = b.config->joint.joint;
  const double v_max = plausibility_.max_joint_speed_radps;
  bool ok = true;
  if (!(m.position_rad >= q_min_rad_[j] && m.position_rad <= q_max_rad_[j])) {
    ++c.encoder_out_of_range;
    ok = false;
  } else if (!(std::abs(m.velocity_radps) <= v_max) ||
             (b.good_feedback_s >= 0.0 &&
              !(std::abs(m.position_rad - b.position_rad) <=
                v_max * std::max(t_s - b.good_feedback_s, 1.0 / b.config->joint.feedback_hz)))) {
    // Faster than any joint moves: the change since the last good frame over the time
    // since it (at least one feedback interval: frames read in one period count as one).
    ++c.encoder_jump;
    ok = false;
  } else if (b.good_feedback_s >= 0.0 && t_s > b.good_feedback_s) {
    // The reported speed against the position change since the last good frame.
    const double fd = (m.position_rad - b.position_rad) / (t_s - b.good_feedback_s);
    if (!(std::abs(m.velocity_radps - fd) <= plausibility_.max_velocity_mismatch_radps)) {
      ++c.encoder_jump;
      ok = false;
    }
  }
  b.feedback_implausible = !ok;
  b.health.implausible = !ok;
  if (!ok) return;
  b.position_rad = m.position_rad;
  b.velocity_radps = m.velocity_radps;
  b.torque_Nm = m.torque_Nm;
  b.good_feedback_s = t_s;
}

// A strain board's force or torque triplet, kept unless it spikes.
void RobotInterface::take_ft(Board& b, BusCounters& c, const Message& m, double t_s) noexcept {
  const bool force = m.kind == MessageKind::kFtForce;
  double& rx_s = force ? b.force_rx_s : b.torque_ft_rx_s;
  check_gap(b, rx_s, t_s);
  rx_s = t_s;
  const double fs =
      force ? b.config->strain.force_full_scale_N : b.config->strain.torque_full_scale_Nm;
  std::array<double, 3>& v = force ? b.force_N : b.torque_ft_Nm;
  double& last_s = force ? b.force_s : b.torque_ft_s;
  // A spike: a channel at full scale, or changed since the last good frame by more than the
  // step per frame interval times the intervals since that frame.
  const double step =
      force ? plausibility_.ft_max_force_step_N : plausibility_.ft_max_torque_step_Nm;
  const double intervals =
      last_s >= 0.0 ? std::max(1.0, (t_s - last_s) * b.config->strain.rate_hz) : 0.0;
  bool ok = true;
  for (std::size_t k = 0; k < 3; ++k) {
    const double x = m.ft_fraction[k] * fs;
    ok = ok && std::abs(m.ft_fraction[k]) < plausibility_.ft_full_scale_fraction &&
         (last_s < 0.0 || std::abs(x - v[k]) <= step * intervals);
  }
  (force ? b.force_implausible : b.torque_implausible) = !ok;
  b.health.implausible = b.force_implausible || b.torque_implausible;
  if (!ok) {
    ++c.ft_spike;
    return;
  }
  for (std::size_t k = 0; k < 3; ++k) v[k] = m.ft_fraction[k] * fs;
  last_s = t_s;
  b.stream_read_s[force ? 0 : 1] = read_s_;
  (force ? b.force_saturated : b.torque_saturated) = m.ft_saturation != 0;
}

void RobotInterface::check_gap(Board& b, double last_s, double t_s) noexcept {
  if (last_s < 0.0 || b.health.silent || !(t_s - last_s > b.silence_allowance_s)) return;
  b.health.silent = true;
  b.health.silent_gap_s = t_s - last_s;
  ++counters_[static_cast<std::size_t>(b.bus)].silences;
}

void RobotInterface::check_silence(Board& b, double now_s) noexcept {
  switch (b.config->kind) {
    case BoardKind::kJoint:
      check_gap(b, b.feedback_s, now_s);
      break;
    case BoardKind::kStrain:
      check_gap(b, b.force_rx_s, now_s);
      check_gap(b, b.torque_ft_rx_s, now_s);
      break;
    case BoardKind::kInertial:
      check_gap(b, b.quaternion_s, now_s);
      check_gap(b, b.gyro_s, now_s);
      check_gap(b, b.accel_s, now_s);
      break;
  }
}

void RobotInterface::take(int bus, const Message& m, double t_s) noexcept {
  BusCounters& c = counters_[static_cast<std::size_t>(bus)];
  Board* b = board_at(bus, m.source);
  if (b == nullptr) {
    ++c.unknown_source;
    return;
  }
  b->health.seen = true;
  b->health.last_frame_s = t_s;
  const BoardKind kind = b->config->kind;
  switch (m.kind) {
    case MessageKind::kFirmwareVersionReply:
      b->health.firmware = m.firmware;
      b->health.firmware_ok =
          m.firmware.protocol_compatible && m.firmware.protocol_major == kProtocolMajor;
      if (active(startup_seq_) && startup_seq_.stage == kStageFirmware) b->replied = true;
      return;
    case MessageKind::kControlModeReply:
      b->health.mode = m.control_mode;
      if ((active(startup_seq_) && startup_seq_.stage == kStageMode &&
           m.control_mode == startup_.joint_mode) ||
          (active(switch_seq_) && !active(shutdown_seq_) &&
           m.control_mode == ControlMode::kTorque) ||
          (active(shutdown_seq_) && shutdown_seq_.stage == kStagePosition &&
           m.control_mode == ControlMode::kPosition)) {
        b->replied = true;
      }
      return;
    case MessageKind::kJointFeedback:
      if (kind != BoardKind::kJoint) break;
      take_joint_feedback(*b, c, m, t_s);
      return;
    case MessageKind::kJointStatus:
      if (kind != BoardKind::kJoint) break;
      b->health.mode = m.control_mode;
      b->health.fault_word = m.fault_word;
      return;
    case MessageKind::kFtForce:
    case MessageKind::kFtTorque:
      if (kind != BoardKind::kStrain) break;
      take_ft(*b, c, m, t_s);
      return;
    case MessageKind::kImuQuaternion:
      if (kind != BoardKind::kInertial) break;
      check_gap(*b, b->quaternion_s, t_s);
      b->quaternion_wxyz = m.imu;
      b->quaternion_s = t_s;
      b->stream_read_s[0] = read_s_;
      return;
    case MessageKind::kImuGyro:
    case MessageKind::kImuAccelerometer: {
      if (kind != BoardKind::kInertial) break;
      const bool gyro = m.kind == MessageKind::kImuGyro;
      std::array<double, 3>& v = gyro ? b->gyro_radps : b->accel_mps2;
      double& last_s = gyro ? b->gyro_s : b->accel_s;
      check_gap(*b, last_s, t_s);
      for (int k = 0; k < 3; ++k)
        v[static_cast<std::size_t>(k)] = m.imu[static_cast<std::size_t>(k)];
      last_s = t_s;
      b->stream_read_s[gyro ? 1 : 2] = read_s_;
      return;
    }
    default:
      break;
  }
  ++c.unexpected;  // host-to-board commands echoed by another host, or a board's wrong kind
}

// Each frame at its receive time on read()'s clock: now_s less how long it waited (the
// transport's clock after the receive less its stamp).
void RobotInterface::drain(double now_s) noexcept {
  const double backlog_s = plausibility_.backlog_after_periods * period_s_;
  read_s_ = now_s;
  for (std::size_t bus = 0; bus < buses_.size(); ++bus) {
    BusCounters& c = counters_[bus];
    for (;;) {
      const int n = buses_[bus]->receive(rx_);
      const std::int64_t clock_ns = n > 0 ? buses_[bus]->receive_clock_ns() : kNoReceiveClock;
      for (int i = 0; i < n; ++i) {
        const CanFrame& f = rx_[static_cast<std::size_t>(i)];
        double t_s = now_s;
        if (clock_ns != kNoReceiveClock && f.timestamp_ns != 0) {
          const double waited_s =
              1e-9 * static_cast<double>(std::max<std::int64_t>(0, clock_ns - f.timestamp_ns));
          t_s = now_s - waited_s;
          if (waited_s > backlog_s) ++c.backlog_frames;
        }
        Message m;
        if (decode(f, m, c.decode) == DecodeStatus::kOk) take(static_cast<int>(bus), m, t_s);
      }
      if (n < static_cast<int>(rx_.size())) break;
    }
  }
}

void RobotInterface::read(double now_s, control::SensorState& s) noexcept {
  drain(now_s);
  for (std::size_t bus = 0; bus < buses_.size(); ++bus) {
    BusCounters& c = counters_[bus];
    c.bus_off = buses_[bus]->status().bus_off;
    if (c.bus_off) ++c.bus_off_reads;
  }
  s.time_s = now_s;
  for (Board& b : boards_) check_silence(b, now_s);
  const double stale = topology_.stale_after_periods * period_s_;
  for (int j = 0; j < model::kNumJoints; ++j) {
    const Board& b = boards_[static_cast<std::size_t>(joint_board_[static_cast<std::size_t>(j)])];
    control::SourceStatus& st = s.joint_status[static_cast<std::size_t>(j)];
    st.valid = b.feedback_s >= 0.0 && !b.health.silent && b.health.fault_word == 0 &&
               !b.feedback_implausible && !counters_[static_cast<std::size_t>(b.bus)].bus_off;
    st.age_s = b.good_feedback_s >= 0.0 ? now_s - b.good_feedback_s : 1e9;
    if (b.good_feedback_s >= 0.0) {
      s.joint_position_rad[j] = b.position_rad;
      s.joint_velocity_radps[j] = b.velocity_radps;
      s.joint_torque_Nm[j] = b.torque_Nm;
    }
  }
  for (int f = 0; f < 2; ++f) {
    const Board& b = boards_[static_cast<std::size_t>(sensor_board_[static_cast<std::size_t>(f)])];
    const double allowance = stale + 1.0 / b.config->strain.rate_hz + 1e-9;
    control::FtMeasurement& ft = s.foot_ft[static_cast<std::size_t>(f)];
    const FtOffset& offset = ft_offsets_[static_cast<std::size_t>(f)];
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      ft.force_N[k] = b.force_N[i] - offset.force_N[i];
      ft.torque_Nm[k] = b.torque_ft_Nm[i] - offset.torque_Nm[i];
    }
    const double last = std::min(b.force_s, b.torque_ft_s);
    // A controller in bus-off takes no part in the bus: nothing it holds from that bus is current.
    const bool off = counters_[static_cast<std::size_t>(b.bus)].bus_off;
    ft.status.valid = !off && !b.health.silent && fresh(b.force_s, now_s, allowance) &&
                      fresh(b.torque_ft_s, now_s, allowance) && !b.force_saturated &&
                      !b.torque_saturated && !b.force_implausible && !b.torque_implausible;
    ft.status.age_s = last >= 0.0 ? now_s - last : 1e9;
  }
  const Board& imu =
      boards_[static_cast<std::size_t>(sensor_board_[static_cast<std::size_t>(Sensor::kImu)])];
  s.imu.orientation_xyzw << imu.quaternion_wxyz[1], imu.quaternion_wxyz[2], imu.quaternion_wxyz[3],
      imu.quaternion_wxyz[0];
  for (int k = 0; k < 3; ++k) {
    s.imu.angular_velocity_radps[k] = imu.gyro_radps[static_cast<std::size_t>(k)];
    s.imu.linear_acceleration_mps2[k] = imu.accel_mps2[static_cast<std::size_t>(k)];
  }
  const double last = std::min({imu.quaternion_s, imu.gyro_s, imu.accel_s});
  s.imu.status.valid =
      last >= 0.0 && !imu.health.silent && !counters_[static_cast<std::size_t>(imu.bus)].bus_off;
  s.imu.status.age_s = last >= 0.0 ? now_s - last : 1e9;
}

void RobotInterface::write(const control::Command& command) noexcept {
  saturated_ = 0;
  for (std::size_t bus = 0; bus < buses_.size(); ++bus) {
    const SetpointWords& words = setpoint_words_[bus];
    if (!words.any) continue;
    std::array<double, 4> tau{};
    for (std::size_t w = 0; w < 4; ++w) {
      if (words.joint[w] >= 0) tau[w] = command.tau_Nm[words.joint[w]];
    }
    std::uint8_t sat = 0;
    const CanFrame f = encode_torque_setpoints(tau, words.limit_Nm, &sat);
    for (std::size_t w = 0; w < 4; ++w) {
      if (words.joint[w] >= 0 && ((sat >> w) & 1u) != 0) saturated_ |= 1u << words.joint[w];
    }
    send(static_cast<int>(bus), f);
    ++counters_[bus].setpoint_frames;
  }
}

void RobotInterface::fail(Sequence& seq, const Board& b, const char* what) noexcept {
  const BusConfig& bus = topology_.buses[static_cast<std::size_t>(b.bus)];
  std::snprintf(error_.data(), error_.size(), "bus '%s' (%s) address %d (%s %s): %s",
                bus.name.c_str(), bus.interface.c_str(), b.config->address,
                board_kind_name(b.config->kind), b.config->name.c_str(), what);
  seq.status = SequenceStatus::kFailed;
}

void RobotInterface::next_stage(Sequence& seq, double now_s) noexcept {
  ++seq.stage;
  seq.attempt = 0;
  seq.sent_s = -1.0;
  seq.stage_start_s = now_s;
  for (Board& b : boards_) b.replied = false;
}

bool RobotInterface::request_stage(Sequence& seq, double now_s, const char* what, bool joint_only,
                                   CanFrame (*make)(const Board&), bool give_up) noexcept {
  bool all = true;
  for (const Board& b : boards_) {
    if (joint_only && b.config->kind != BoardKind::kJoint) continue;
    all = all && b.replied;
  }
  if (all && seq.sent_s >= 0.0) return true;
  if (seq.sent_s >= 0.0 && now_s - seq.sent_s < startup_.reply_timeout_s) return false;
  if (seq.attempt >= startup_.attempts) {
    if (give_up) return true;
    for (const Board& b : boards_) {
      if ((joint_only && b.config->kind != BoardKind::kJoint) || b.replied) continue;
      char msg[160];
      std::snprintf(msg, sizeof msg, "no reply to %s after %d attempts of %.0f ms", what,
                    startup_.attempts, 1e3 * startup_.reply_timeout_s);
      fail(seq, b, msg);
      return false;
    }
  }
  for (const Board& b : boards_) {
    if ((joint_only && b.config->kind != BoardKind::kJoint) || b.replied) continue;
    const CanFrame f = make(b);
    send(b.bus, f);
    if (f.data[0] == static_cast<std::uint8_t>(MotorCommand::kSetControlMode)) {
      // the mode is read back in the same attempt
      send(b.bus, encode_motor_command(MotorCommand::kGetControlMode, b.config->address));
    }
  }
  ++seq.attempt;
  seq.sent_s = now_s;
  return false;
}

bool RobotInterface::enter_step(Sequence& seq, double now_s) noexcept {
  if (seq.status != SequenceStatus::kPending) return false;
  drain(now_s);
  if (seq.stage_start_s < 0.0) {  // the first call: the first stage starts now
    seq.stage_start_s = now_s;
    for (Board& b : boards_) b.replied = false;
  }
  return true;
}

SequenceStatus RobotInterface::startup_step(double now_s) noexcept {
  Sequence& seq = startup_seq_;
  if (!enter_step(seq, now_s)) return seq.status;
  switch (seq.stage) {
    case kStageFirmware:
      if (request_stage(seq, now_s, "GET_FIRMWARE_VERSION", false, [](const Board& b) {
            return encode_get_firmware_version(b.config->address);
          })) {
        for (const Board& b : boards_) {
          if (b.health.firmware_ok &&
              b.health.firmware.protocol_minor < startup_.min_protocol_minor) {
            char msg[160];
            std::snprintf(msg, sizeof msg,
                          "firmware %d.%d.%d speaks protocol %d.%d, the start-up needs %d.%d or "
                          "later (POSITION_MOVE)",
                          b.health.firmware.major, b.health.firmware.minor, b.health.firmware.build,
                          b.health.firmware.protocol_major, b.health.firmware.protocol_minor,
                          kProtocolMajor, startup_.min_protocol_minor);
            fail(seq, b, msg);
            return seq.status;
          }
          if (!b.health.firmware_ok) {
            char msg[160];
            std::snprintf(msg, sizeof msg,
                          "firmware %d.%d.%d speaks protocol %d.%d, the host %d.%d",
                          b.health.firmware.major, b.health.firmware.minor, b.health.firmware.build,
                          b.health.firmware.protocol_major, b.health.firmware.protocol_minor,
                          kProtocolMajor, kProtocolMinor);
            fail(seq, b, msg);
            return seq.status;
          }
        }
        next_stage(seq, now_s);
      }
      break;
    case kStagePolicy:
      for (const Board& b : boards_)
        send(b.bus, encode_set_broadcast_policy(b.config->address, broadcast_mask(b.config->kind)));
      next_stage(seq, now_s);
      break;
    case kStageMode: {
      const bool torque = startup_.joint_mode == ControlMode::kTorque;
      if (request_stage(seq, now_s,
                        torque ? "SET_CONTROL_MODE torque (read back with GET_CONTROL_MODE)"
                               : "SET_CONTROL_MODE position (read back with GET_CONTROL_MODE)",
                        true, torque ? set_torque_mode : set_position_mode)) {
        next_stage(seq, now_s);
      }
      break;
    }
    case kStageRun:
      for (const Board& b : boards_) {
        if (b.config->kind != BoardKind::kJoint) continue;
        send(b.bus, encode_motor_command(MotorCommand::kEnablePwmPad, b.config->address));
        send(b.bus, encode_motor_command(MotorCommand::kControllerRun, b.config->address));
      }
      next_stage(seq, now_s);
      break;
    case kStageStreams: {
      const double since = seq.stage_start_s;
      const Board* missing = nullptr;
      for (const Board& b : boards_) {
        bool ok = false;
        switch (b.config->kind) {
          case BoardKind::kJoint:
            ok = b.stream_read_s[0] >= since;
            break;
          case BoardKind::kStrain:
            ok = b.stream_read_s[0] >= since && b.stream_read_s[1] >= since;
            break;
          case BoardKind::kInertial:
            ok = b.stream_read_s[0] >= since && b.stream_read_s[1] >= since &&
                 b.stream_read_s[2] >= since;
            break;
        }
        if (!ok) {
          missing = &b;
          break;
        }
      }
      if (missing == nullptr) {
        next_stage(seq, now_s);
        seq.status = SequenceStatus::kDone;
      } else if (now_s - since > startup_.streams_timeout_s) {
        char msg[160];
        std::snprintf(msg, sizeof msg,
                      "its periodic frames did not arrive within %.0f ms of CONTROLLER_RUN",
                      1e3 * startup_.streams_timeout_s);
        fail(seq, *missing, msg);
      }
      break;
    }
    default:
      seq.status = SequenceStatus::kDone;
      break;
  }
  return seq.status;
}

void RobotInterface::report_unheld(const char* what) noexcept {
  // A board that answered but sends no feedback (a reset board answers from idle, its controller
  // not running) cannot be taken for holding either.
  const Board* first = nullptr;
  int n = 0;
  for (const Board& b : boards_) {
    if (b.config->kind != BoardKind::kJoint || (b.replied && !b.health.silent)) continue;
    shutdown_unheld_ |= 1u << b.config->joint.joint;
    if (first == nullptr) first = &b;
    ++n;
  }
  if (first == nullptr) return;
  const BusConfig& bus = topology_.buses[static_cast<std::size_t>(first->bus)];
  std::snprintf(shutdown_report_.data(), shutdown_report_.size(),
                "shut-down: %d joint board(s) not holding (no reply to %s after %d attempts of "
                "%.0f ms, or silent), the first bus '%s' (%s) address %d (%s); the others hold "
                "position",
                n, what, startup_.attempts, 1e3 * startup_.reply_timeout_s, bus.name.c_str(),
                bus.interface.c_str(), first->config->address, first->config->name.c_str());
}

bool RobotInterface::shutdown_holding() const noexcept {
  return shutdown_seq_.status != SequenceStatus::kPending || shutdown_seq_.stage > kStagePosition;
}

SequenceStatus RobotInterface::shutdown_step(double now_s, bool supported,
                                             const model::JointVector* hold_rad,
                                             double hold_speed_radps) noexcept {
  Sequence& seq = shutdown_seq_;
  if (!enter_step(seq, now_s)) return seq.status;
  switch (seq.stage) {
    case kStagePosition: {
      // A board takes the hold posture as soon as it has switched (its reply read back).
      for (const Board& b : boards_) {
        if (hold_rad == nullptr || b.config->kind != BoardKind::kJoint || !b.replied) continue;
        const int j = b.config->joint.joint;
        if (((shutdown_moved_ >> j) & 1u) != 0) continue;
        send(b.bus, encode_position_move(b.config->address, (*hold_rad)[j], hold_speed_radps));
        shutdown_moved_ |= 1u << j;
      }
      const char* what = "SET_CONTROL_MODE position (read back with GET_CONTROL_MODE)";
      if (request_stage(seq, now_s, what, true, set_position_mode, true)) {
        report_unheld("SET_CONTROL_MODE position");
        next_stage(seq, now_s);
      }
      break;
    }
    case kStageSupported:
      if (!supported) break;
      for (const Board& b : boards_) {
        if (b.config->kind != BoardKind::kJoint) continue;
        send(b.bus, encode_motor_command(MotorCommand::kControllerIdle, b.config->address));
        send(b.bus, encode_motor_command(MotorCommand::kDisablePwmPad, b.config->address));
      }
      next_stage(seq, now_s);
      seq.status = SequenceStatus::kDone;
      break;
    default:
      seq.status = SequenceStatus::kDone;
      break;
  }
  return seq.status;
}

}  // namespace icub::firmware_if

namespace icub::firmware_if {

void RobotInterface::move_to(const model::JointVector& q_rad, double speed_radps) noexcept {
  for (const Board& b : boards_) {
    if (b.config->kind != BoardKind::kJoint) continue;
    send(b.bus, encode_position_move(b.config->address, q_rad[b.config->joint.joint], speed_radps));
  }
}

SequenceStatus RobotInterface::torque_switch_step(double now_s) noexcept {
  Sequence& seq = switch_seq_;
  if (!enter_step(seq, now_s)) return seq.status;
  if (request_stage(seq, now_s, "SET_CONTROL_MODE torque (read back with GET_CONTROL_MODE)", true,
                    set_torque_mode)) {
    next_stage(seq, now_s);
    seq.status = SequenceStatus::kDone;
  }
  return seq.status;
}

}  // namespace icub::firmware_if
