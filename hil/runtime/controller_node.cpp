#include "hil/runtime/controller_node.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

namespace icub::hil {
namespace {

firmware_if::StartupConfig startup_for(const ControllerNodeConfig& node) {
  firmware_if::StartupConfig s = node.startup;
  if (node.crane.enabled) {
    s.joint_mode = firmware_if::ControlMode::kPosition;
    s.min_protocol_minor = s.min_protocol_minor > 1 ? s.min_protocol_minor : 1;
  }
  return s;
}

}  // namespace

void check_crane_startup_config(const CraneStartupConfig& c) {
  if (!c.enabled) return;
  config::check_fields("startup.crane", c);
  config::require(c.homing_timeout_s > c.homing_settle_s, "startup.crane.homing_timeout_s",
                  "> startup.crane.homing_settle_s (s)");
  config::require(c.ground_timeout_s > c.ground_settle_s, "startup.crane.ground_timeout_s",
                  "> startup.crane.ground_settle_s (s)");
}

void check_controller_node_config(const ControllerNodeConfig& c, const model::Model& model) {
  check_crane_startup_config(c.crane);
  config::require(c.crane.enabled || c.startup.joint_mode == firmware_if::ControlMode::kTorque,
                  "startup.interface.joint_mode",
                  "torque without the crane start-up (position mode is the crane start-up's, "
                  "startup.crane.enabled: true)");
  if (!c.crane.enabled) return;
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double q = c.crane.home_rad[j];
    config::require(
        q >= model.q_lower_rad[j] && q <= model.q_upper_rad[j], "startup.crane.home_rad",
        std::string("inside the joint limits: ") + model::kJointNames[j] + " " + std::to_string(q) +
            " rad outside [" + std::to_string(model.q_lower_rad[j]) + ", " +
            std::to_string(model.q_upper_rad[j]) + "]");
  }
}

const char* node_state_name(NodeState s) noexcept {
  switch (s) {
    case NodeState::kStartingUp:
      return "starting_up";
    case NodeState::kHoming:
      return "homing";
    case NodeState::kCalibrating:
      return "calibrating";
    case NodeState::kAwaitingGround:
      return "awaiting_ground";
    case NodeState::kSwitchingToTorque:
      return "switching_to_torque";
    case NodeState::kRunning:
      return "running";
    case NodeState::kSafeStop:
      return "safe_stop";
    case NodeState::kStopping:
      return "stopping";
    case NodeState::kStopped:
      return "stopped";
    case NodeState::kFailed:
      return "failed";
  }
  return "?";
}

const char* stop_cause_name(StopCause c) noexcept {
  switch (c) {
    case StopCause::kNone:
      return "none";
    case StopCause::kRequested:
      return "requested";
    case StopCause::kControllerFault:
      return "controller fault";
    case StopCause::kStartupFault:
      return "start-up fault";
  }
  return "?";
}

ControllerNode::ControllerNode(const firmware_if::Topology& topology,
                               std::span<firmware_if::CanTransport* const> buses,
                               const model::Model& model, const control::ControllerConfig& config,
                               const ControllerNodeConfig& node)
    : interface_(topology, buses, startup_for(node)),
      controller_(model, config),
      config_(node),
      calibrator_(model, node.crane.calibration),
      weight_N_(model.total_mass_kg * model.gravity_W.norm()) {
  check_controller_node_config(node, model);
}

void ControllerNode::enter(NodeState s, double now_s) noexcept {
  state_ = s;
  state_since_s_ = now_s;
  condition_since_s_ = -1.0;
}

void ControllerNode::control_cycle(double now_s) noexcept {
  const std::int64_t t0 = now_ns();
  interface_.read(now_s, sensors_);
  const std::int64_t t1 = now_ns();
  const control::Command& command = controller_.update(sensors_);
  const std::int64_t t2 = now_ns();
  interface_.write(command);
  phases_ = {t1 - t0, t2 - t1, now_ns() - t2};
  ++control_cycles_;
}

void ControllerNode::startup_fault(double now_s, const char* what) noexcept {
  std::snprintf(error_.data(), error_.size(), "crane start-up, %s: %.200s", node_state_name(state_),
                what);
  stop_cause_ = StopCause::kStartupFault;
  enter(NodeState::kStopping, now_s);  // the boards hold position: the shut-down's first step
}

void ControllerNode::check_safe_stop(double now_s) noexcept {
  if (controller_.phase() == control::Phase::kSafeStop) {
    stop_cause_ = stop_requested_ ? StopCause::kRequested : StopCause::kControllerFault;
    enter(NodeState::kSafeStop, now_s);
    switch_to_hold(now_s);  // in this period when there is no delay
  }
}

void ControllerNode::note_unheld() noexcept {
  if (error_[0] == '\0' && interface_.shutdown_unheld_joints() != 0) {
    std::snprintf(error_.data(), error_.size(), "%s", interface_.shutdown_report());
  }
}

void ControllerNode::switch_to_hold(double now_s) noexcept {
  if (now_s - state_since_s_ + 1e-9 < config_.safe_stop_switch_delay_s) return;
  // Not supported yet: the boards are idled only from kStopping.
  const firmware_if::SequenceStatus s = interface_.shutdown_step(
      now_s, false, &controller_.hold_posture(), config_.safe_stop_hold_speed_radps);
  if (s == firmware_if::SequenceStatus::kFailed) {
    enter(NodeState::kFailed, now_s);
  } else if (interface_.shutdown_holding()) {
    note_unheld();
    enter(NodeState::kStopping, now_s);
  }
}

void ControllerNode::shutdown(double now_s) noexcept {
  const firmware_if::SequenceStatus s = interface_.shutdown_step(now_s, supported_);
  note_unheld();
  if (s == firmware_if::SequenceStatus::kDone) enter(NodeState::kStopped, now_s);
  if (s == firmware_if::SequenceStatus::kFailed) enter(NodeState::kFailed, now_s);
}

bool ControllerNode::held(bool condition, double now_s, double settle_s) noexcept {
  if (!condition) {
    condition_since_s_ = -1.0;
    return false;
  }
  if (condition_since_s_ < 0.0) condition_since_s_ = now_s;
  return now_s - condition_since_s_ + 1e-9 >= settle_s;
}

// One period of the crane start-up's position-mode phases (kHoming .. kAwaitingGround).
void ControllerNode::crane_cycle(double now_s) noexcept {
  const CraneStartupConfig& c = config_.crane;
  interface_.read(now_s, sensors_);
  const double in_state_s = now_s - state_since_s_;
  switch (state_) {
    case NodeState::kHoming: {
      int worst = -1;
      double worst_err = 0.0;
      bool ok = true;
      for (int j = 0; j < model::kNumJoints; ++j) {
        const double err = std::abs(sensors_.joint_position_rad[j] - c.home_rad[j]);
        const bool there = sensors_.joint_status[static_cast<std::size_t>(j)].valid &&
                           err <= c.homing_tolerance_rad &&
                           std::abs(sensors_.joint_velocity_radps[j]) <= c.still_radps;
        ok = ok && there;
        if (!there && (worst < 0 || err > worst_err)) {
          worst = j;
          worst_err = err;
        }
      }
      if (held(ok, now_s, c.homing_settle_s)) {
        calibrator_.reset();
        enter(NodeState::kCalibrating, now_s);
      } else if (!ok && in_state_s > c.homing_timeout_s) {
        char what[160];
        std::snprintf(what, sizeof what,
                      "joint %s not at home after %.1f s: %.2f deg away (tolerance %.2f deg)",
                      model::kJointNames[worst], c.homing_timeout_s,
                      worst_err * 180.0 / std::numbers::pi,
                      c.homing_tolerance_rad * 180.0 / std::numbers::pi);
        startup_fault(now_s, what);
      }
      break;
    }
    case NodeState::kCalibrating:
      calibrator_.add(sensors_);
      if (!calibrator_.done()) break;
      if (!calibrator_.result().ok()) {
        startup_fault(now_s, calibrator_.result().message.data());
        break;
      }
      {
        std::array<firmware_if::FtOffset, 2> offsets{};
        for (std::size_t f = 0; f < 2; ++f) {
          const control::FtWrench& e = calibrator_.result().feet[f].offset;
          for (int k = 0; k < 3; ++k) {
            offsets[f].force_N[static_cast<std::size_t>(k)] = e.force_N[k];
            offsets[f].torque_Nm[static_cast<std::size_t>(k)] = e.torque_Nm[k];
          }
        }
        interface_.set_ft_offsets(offsets);
      }
      enter(NodeState::kAwaitingGround, now_s);
      break;
    case NodeState::kAwaitingGround: {
      // The contact force of a foot: its calibrated reading minus the free foot's.
      double load = 0.0;
      bool valid = true;
      for (std::size_t f = 0; f < 2; ++f) {
        const control::FtMeasurement& ft = sensors_.foot_ft[f];
        valid = valid && ft.status.valid;
        load += (ft.force_N - calibrator_.result().feet[f].predicted.force_N).norm();
      }
      bool still = sensors_.imu.status.valid &&
                   sensors_.imu.angular_velocity_radps.norm() <= c.still_gyro_radps;
      for (int j = 0; j < model::kNumJoints; ++j) {
        still = still && std::abs(sensors_.joint_velocity_radps[j]) <= c.still_radps;
      }
      const bool ground = valid && still && load >= c.ground_load_fraction * weight_N_;
      if (held(ground, now_s, c.ground_settle_s)) {
        // The first setpoints (the gain ramp at zero: gravity compensation) reach the boards a
        // period before their mode changes (kSwitchingToTorque's first step, next period): a
        // board switches with the setpoint it already holds. The controller runs every period
        // from here on.
        controller_.activate();
        enter(NodeState::kSwitchingToTorque, now_s);
        control_cycle(now_s);
      } else if (!ground && in_state_s > c.ground_timeout_s) {
        char what[160];
        std::snprintf(what, sizeof what,
                      "after %.0f s the feet carry %.0f N of the %.0f N weight (need %.0f%%), "
                      "F/T %s, robot %s",
                      c.ground_timeout_s, load, weight_N_, 100.0 * c.ground_load_fraction,
                      valid ? "valid" : "invalid", still ? "still" : "moving");
        startup_fault(now_s, what);
      }
      break;
    }
    default:
      break;
  }
}

NodeState ControllerNode::cycle(double now_s) noexcept {
  switch (state_) {
    case NodeState::kStartingUp: {
      if (stop_requested_) {  // nothing was driven yet: straight to the shut-down
        stop_cause_ = StopCause::kRequested;
        enter(NodeState::kStopping, now_s);
        return cycle(now_s);
      }
      const firmware_if::SequenceStatus s = interface_.startup_step(now_s);
      if (s == firmware_if::SequenceStatus::kFailed) {
        enter(NodeState::kFailed, now_s);
      } else if (s == firmware_if::SequenceStatus::kDone && config_.crane.enabled) {
        interface_.read(now_s, sensors_);
        interface_.move_to(config_.crane.home_rad, config_.crane.homing_speed_radps);
        enter(NodeState::kHoming, now_s);
      } else if (s == firmware_if::SequenceStatus::kDone) {
        controller_.activate();
        enter(NodeState::kRunning, now_s);
        control_cycle(now_s);
      }
      break;
    }
    case NodeState::kHoming:
    case NodeState::kCalibrating:
    case NodeState::kAwaitingGround:
      if (stop_requested_) {  // position mode, nothing driven in torque: the shut-down
        stop_cause_ = StopCause::kRequested;
        enter(NodeState::kStopping, now_s);
        return cycle(now_s);
      }
      crane_cycle(now_s);
      if (state_ == NodeState::kStopping) return cycle(now_s);
      break;
    case NodeState::kSwitchingToTorque: {
      if (stop_requested_) controller_.request_safe_stop();
      control_cycle(now_s);
      const firmware_if::SequenceStatus s = interface_.torque_switch_step(now_s);
      check_safe_stop(now_s);
      if (state_ != NodeState::kSwitchingToTorque) break;
      if (s == firmware_if::SequenceStatus::kDone) {
        enter(NodeState::kRunning, now_s);
      } else if (s == firmware_if::SequenceStatus::kFailed) {
        startup_fault(now_s, interface_.startup_error());
      }
      break;
    }
    case NodeState::kRunning:
      if (stop_requested_) controller_.request_safe_stop();
      control_cycle(now_s);
      check_safe_stop(now_s);
      break;
    case NodeState::kSafeStop:
      control_cycle(now_s);  // the controller's torque hold until the boards have switched
      switch_to_hold(now_s);
      break;
    case NodeState::kStopping:
      shutdown(now_s);
      break;
    case NodeState::kStopped:
    case NodeState::kFailed:
      break;
  }
  return state_;
}

}  // namespace icub::hil
