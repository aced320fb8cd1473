#include "hil/sil/fault_injector.hpp"

#include <algorithm>
#include <cmath>

#include "firmware_if/protocol.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

model::Foot foot_of(firmware_if::Sensor s) noexcept {
  return s == firmware_if::Sensor::kLeftFootFt ? model::Foot::kLeft : model::Foot::kRight;
}

bool is_frame_fault(FaultKind k) noexcept {
  return k == FaultKind::kFrameLoss || k == FaultKind::kLossBurst || k == FaultKind::kLateFrames ||
         k == FaultKind::kDuplicatedFrames || k == FaultKind::kCorruptPayload ||
         k == FaultKind::kWrongDlc;
}

}  // namespace

FaultInjector::FaultInjector(const FaultScenario& scenario, double start_s, double period_s)
    : s_(scenario), start_s_(start_s), period_s_(period_s) {
  double duration = s_.when.duration_s;
  if (s_.when.duration_cycles >= 1) duration = s_.when.duration_cycles * period_s;
  end_s_ = duration < 0.0 ? -1.0 : start_s_ + duration;
}

void FaultInjector::attach(CanLoop& loop) {
  const firmware_if::Topology& topology = loop.node().interface().topology();
  switch (s_.kind) {
    case FaultKind::kSilentJointBoard:
    case FaultKind::kBoardReset:
    case FaultKind::kOverCurrent:
    case FaultKind::kEncoderJump:
    case FaultKind::kEncoderOutOfRange:
      bus_ = topology.joints[static_cast<std::size_t>(s_.where.joint_index)].bus;
      break;
    case FaultKind::kFtSpike:
    case FaultKind::kFtLoss:
    case FaultKind::kImuLoss:
      bus_ = topology.sensors[static_cast<std::size_t>(s_.where.sensor_id)].bus;
      break;
    default:
      bus_ = s_.where.bus_index;
      break;
  }
  if (s_.kind == FaultKind::kBabblingNode) {
    babbler_ = std::make_unique<hil::BabblingNode>(loop.spare_port(bus_), s_.parameters.id,
                                                   s_.parameters.frames_per_cycle);
  }
  rx_sets_.assign(static_cast<std::size_t>(loop.num_buses()), -1);
  tx_sets_.assign(static_cast<std::size_t>(loop.num_buses()), -1);
  loop.set_period_hook(this);
}

hil::FrameFaults FaultInjector::frame_faults() const noexcept {
  hil::FrameFaults f;
  f.id_mask = s_.where.id_mask;
  f.id_match = s_.where.id_match;
  const FaultParameters& p = s_.parameters;
  switch (s_.kind) {
    case FaultKind::kFrameLoss:
      f.drop_probability = p.probability;
      break;
    case FaultKind::kLossBurst:
      f.burst_length_cycles = p.burst_cycles;
      f.burst_period_cycles = p.burst_period_cycles;
      break;
    case FaultKind::kLateFrames:
      f.delay_cycles = p.delay_cycles;
      break;
    case FaultKind::kDuplicatedFrames:
      f.duplicate_probability = p.probability;
      break;
    case FaultKind::kCorruptPayload:
      f.corrupt_probability = p.probability;
      break;
    case FaultKind::kWrongDlc:
      f.wrong_dlc_probability = p.probability;
      break;
    default:
      break;
  }
  return f;
}

void FaultInjector::switch_on(CanLoop& loop, double t_s) noexcept {
  on_ = true;
  obs_.start_s = t_s;
  counters_at_start_ = last_counters_ = counter_sum(loop);
  if (!is_frame_fault(s_.kind)) obs_.first_hit_s = t_s;
  hil::VirtualBoardSet& boards = loop.boards();
  const int joint = s_.where.joint_index;
  switch (s_.kind) {
    case FaultKind::kFrameLoss:
    case FaultKind::kLossBurst:
    case FaultKind::kLateFrames:
    case FaultKind::kDuplicatedFrames:
    case FaultKind::kCorruptPayload:
    case FaultKind::kWrongDlc: {
      // On top of whatever else acts on the ports: switch_off removes these sets only.
      const hil::FrameFaults f = frame_faults();
      for (int b = 0; b < loop.num_buses(); ++b) {
        if (bus_ >= 0 && b != bus_) continue;
        hil::FaultInjectingTransport* port = loop.faults(b);
        if (port == nullptr) continue;
        const auto u = static_cast<std::size_t>(b);
        // Late frames only exist on the receive side (the decorator holds what it received).
        if (s_.where.direction != FrameDirection::kToBoards || s_.kind == FaultKind::kLateFrames) {
          rx_sets_[u] = port->add_receive_faults(f);
        }
        if (s_.where.direction != FrameDirection::kToHost && s_.kind != FaultKind::kLateFrames) {
          tx_sets_[u] = port->add_send_faults(f);
        }
      }
      break;
    }
    case FaultKind::kSilentJointBoard:
      boards.joint_board(joint).set_silent(true);
      break;
    case FaultKind::kBoardReset:
      boards.joint_board(joint).reset();
      break;
    case FaultKind::kOverCurrent:
      boards.joint_board(joint).inject_fault(firmware_if::kJointFaultOverCurrent);
      break;
    case FaultKind::kEncoderJump:
      boards.joint_board(joint).inject_position_offset(s_.parameters.offset_rad);
      break;
    case FaultKind::kEncoderOutOfRange:
      boards.joint_board(joint).inject_position_value(model::icub_model().q_upper_rad[joint] +
                                                      s_.parameters.beyond_limit_rad);
      break;
    case FaultKind::kFtSpike: {
      const FaultParameters& p = s_.parameters;
      boards.strain_board(foot_of(s_.where.sensor_id))
          .inject_ft_spike(model::Vec3(p.force_N[0], p.force_N[1], p.force_N[2]),
                           model::Vec3(p.torque_Nm[0], p.torque_Nm[1], p.torque_Nm[2]), p.frames);
      break;
    }
    case FaultKind::kFtLoss:
      boards.strain_board(foot_of(s_.where.sensor_id)).set_silent(true);
      break;
    case FaultKind::kImuLoss:
      boards.imu_board().set_silent(true);
      break;
    case FaultKind::kBusOff:
      loop.set_host_bus_off(bus_, true);
      break;
    case FaultKind::kBabblingNode:
      break;  // cycle() every period while on
    case FaultKind::kControllerOverrun:
      loop.skip_host_periods(s_.parameters.overrun_cycles);
      break;
  }
}

void FaultInjector::switch_off(CanLoop& loop, double t_s) noexcept {
  on_ = false;
  done_ = true;
  obs_.end_s = t_s;
  hil::VirtualBoardSet& boards = loop.boards();
  const int joint = s_.where.joint_index;
  for (int b = 0; b < loop.num_buses(); ++b) {
    const auto u = static_cast<std::size_t>(b);
    if (hil::FaultInjectingTransport* port = loop.faults(b)) {
      port->remove_receive_faults(rx_sets_[u]);
      port->remove_send_faults(tx_sets_[u]);
    }
    rx_sets_[u] = tx_sets_[u] = -1;
  }
  switch (s_.kind) {
    case FaultKind::kSilentJointBoard:
      boards.joint_board(joint).set_silent(false);
      break;
    case FaultKind::kEncoderJump:
      boards.joint_board(joint).inject_position_offset(0.0);
      break;
    case FaultKind::kEncoderOutOfRange:
      boards.joint_board(joint).inject_position_value(std::nan(""));
      break;
    case FaultKind::kFtLoss:
      boards.strain_board(foot_of(s_.where.sensor_id)).set_silent(false);
      break;
    case FaultKind::kImuLoss:
      boards.imu_board().set_silent(false);
      break;
    case FaultKind::kBusOff:
      loop.set_host_bus_off(bus_, false);
      break;
    default:
      break;  // one-shot faults (reset, OverCurrent, spike, overrun) and frame faults
  }
}

std::uint64_t FaultInjector::counter_sum(CanLoop& loop) const noexcept {
  std::uint64_t n = 0;
  const firmware_if::RobotInterface& host = loop.node().interface();
  for (int b = 0; b < loop.num_buses(); ++b) {
    if (bus_ >= 0 && b != bus_) continue;
    const firmware_if::BusCounters& c = host.counters(b);
    n += c.decode.rejected() + c.encoder_out_of_range + c.encoder_jump;
  }
  return n;
}

// Any joint, F/T or the IMU on the bus invalid in this period's SensorState.
bool FaultInjector::source_invalid_on(CanLoop& loop, int bus) const noexcept {
  const control::SensorState& s = loop.node().sensors();
  const firmware_if::Topology& topology = loop.node().interface().topology();
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (topology.joints[static_cast<std::size_t>(j)].bus == bus &&
        !s.joint_status[static_cast<std::size_t>(j)].valid) {
      return true;
    }
  }
  for (int k = 0; k < firmware_if::kNumSensors; ++k) {
    if (topology.sensors[static_cast<std::size_t>(k)].bus != bus) continue;
    const auto sensor = static_cast<firmware_if::Sensor>(k);
    const control::SourceStatus& st =
        sensor == firmware_if::Sensor::kImu
            ? s.imu.status
            : s.foot_ft[static_cast<std::size_t>(foot_of(sensor))].status;
    if (!st.valid) return true;
  }
  return false;
}

// A board on the fault's buses latched silent by the host (a gap in its frames).
bool FaultInjector::board_silent(CanLoop& loop) const noexcept {
  const firmware_if::RobotInterface& host = loop.node().interface();
  const firmware_if::Topology& topology = host.topology();
  for (int b = 0; b < loop.num_buses(); ++b) {
    if (bus_ >= 0 && b != bus_) continue;
    const auto n = static_cast<int>(topology.buses[static_cast<std::size_t>(b)].boards.size());
    for (int k = 0; k < n; ++k) {
      if (host.health(b, k).silent) return true;
    }
  }
  return false;
}

bool FaultInjector::detected(CanLoop& loop) const noexcept {
  const control::SensorState& s = loop.node().sensors();
  switch (s_.kind) {
    case FaultKind::kSilentJointBoard:
    case FaultKind::kBoardReset:
    case FaultKind::kOverCurrent:
    case FaultKind::kEncoderJump:
    case FaultKind::kEncoderOutOfRange:
      return !s.joint_status[static_cast<std::size_t>(s_.where.joint_index)].valid;
    case FaultKind::kFtSpike:
    case FaultKind::kFtLoss:
      return !s.foot_ft[static_cast<std::size_t>(foot_of(s_.where.sensor_id))].status.valid;
    case FaultKind::kImuLoss:
      return !s.imu.status.valid;
    case FaultKind::kBusOff:
    case FaultKind::kBabblingNode:
      return source_invalid_on(loop, bus_);
    case FaultKind::kCorruptPayload:
    case FaultKind::kWrongDlc:
      return counter_sum(loop) > counters_at_start_;
    case FaultKind::kControllerOverrun:
      return loop.host_periods_skipped() > 0;
    case FaultKind::kFrameLoss:
    case FaultKind::kLossBurst:
    case FaultKind::kLateFrames:
    case FaultKind::kDuplicatedFrames:
      // Nothing to detect per frame (docs/FAULTS.md); a gap beyond a board's allowance (long
      // bursts, the onset of a long delay) is its silence.
      return board_silent(loop);
  }
  return false;
}

void FaultInjector::before_period(CanLoop& loop, double t_s) noexcept {
  const double eps = 0.25 * period_s_;
  if (!on_ && !done_ && t_s + eps >= start_s_) switch_on(loop, t_s);
  if (on_ && end_s_ >= 0.0 && t_s + eps >= end_s_) switch_off(loop, t_s);
  if (on_ && babbler_) babbler_->cycle();
}

std::uint64_t FaultInjector::frames_hit(CanLoop& loop) const noexcept {
  std::uint64_t n = 0;
  for (int b = 0; b < loop.num_buses(); ++b) {
    if (const hil::FaultInjectingTransport* port = loop.faults(b)) {
      for (const hil::FaultCounters* c : {&port->receive_counters(), &port->send_counters()}) {
        n += c->dropped + c->delayed + c->duplicated + c->corrupted + c->wrong_dlc;
      }
    }
  }
  return n;
}

void FaultInjector::after_period(CanLoop& loop, double t_s) noexcept {
  const control::Command& c = loop.node().command();
  if (obs_.start_s < 0.0) return;
  ++obs_.periods;
  // A random frame fault takes effect with the first frame it hits: its detection runs from then.
  const std::uint64_t hits = frames_hit(loop);
  if (obs_.first_hit_s < 0.0 && hits > 0) obs_.first_hit_s = t_s;
  if (s_.kind == FaultKind::kCorruptPayload || s_.kind == FaultKind::kWrongDlc) {
    const std::uint64_t rejected = counter_sum(loop);
    if (rejected > last_counters_ && hits == last_hits_ && on_)
      obs_.detections_in_the_hit_period = false;
    last_counters_ = rejected;
  }
  last_hits_ = hits;
  if (obs_.detected_s < 0.0 && detected(loop)) obs_.detected_s = t_s;
  if (obs_.degraded_s < 0.0 && c.degraded != 0) obs_.degraded_s = t_s;
  obs_.degraded_bits |= c.degraded;
  if (c.degraded != 0 && obs_.degraded_count < static_cast<int>(obs_.degraded_at_s.size())) {
    obs_.degraded_at_s[static_cast<std::size_t>(obs_.degraded_count++)] = t_s;
  }
  if (obs_.safe_stop_s < 0.0 && c.phase == control::Phase::kSafeStop) obs_.safe_stop_s = t_s;
  const model::JointVector& limit = model::icub_model().torque_limit_Nm;
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (!std::isfinite(c.tau_Nm[j]) || std::abs(c.tau_Nm[j]) > limit[j] + 1e-9) {
      obs_.torques_ok = false;
    }
    if (std::isfinite(c.tau_Nm[j])) {
      obs_.worst_torque_ratio = std::max(obs_.worst_torque_ratio, std::abs(c.tau_Nm[j]) / limit[j]);
    }
  }
}

}  // namespace icub::hil
