#include "hil/sil/can_loop.hpp"

#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>

namespace icub::hil {

CanLoop::CanLoop(const CanLoopConfig& config, const model::Model& plant)
    : period_ns_(std::llround(config.loop.controller.period_s * 1e9)),
      read_at_ns_(config.read_at_ns) {
  if (std::llround(config.loop.sim.period_s * 1e9) != period_ns_) {
    throw std::invalid_argument("CanLoop: the simulator's period_s (" +
                                std::to_string(config.loop.sim.period_s) +
                                ") differs from the controller's (" +
                                std::to_string(config.loop.controller.period_s) + ")");
  }
  if (read_at_ns_ <= 0 || read_at_ns_ >= period_ns_) {
    throw std::invalid_argument("CanLoop: read_at_ns must lie inside the period (0, " +
                                std::to_string(period_ns_) + ") ns");
  }
  const firmware_if::Topology& topology = config.topology;
  if (config.candump_capacity > 0) {
    candump_ = std::make_unique<firmware_if::CandumpRecorder>(config.candump_capacity);
  }
  std::vector<firmware_if::CanTransport*> host_ports, board_ports;
  for (const firmware_if::BusConfig& b : topology.buses) {
    firmware_if::VirtualBusConfig bc;
    bc.bitrate_bps = b.bitrate_bps;
    bc.rx_queue_frames = config.rx_queue_frames;
    bc.tx_queue_frames = config.tx_queue_frames;
    buses_.push_back(std::make_unique<firmware_if::VirtualBus>(bc));
    if (candump_) buses_.back()->set_observer(&candump_->observer(b.interface));
    ports_.push_back(std::make_unique<firmware_if::VirtualBusPort>(*buses_.back(), "host"));
    firmware_if::CanTransport* host = ports_.back().get();
    if (config.fault_ports) {
      faults_.push_back(
          std::make_unique<hil::FaultInjectingTransport>(*host, config.fault_seed + buses_.size()));
      host = faults_.back().get();
    }
    host_ports.push_back(host);
  }
  for (std::size_t b = 0; b < topology.buses.size(); ++b) {
    for (const firmware_if::BoardConfig& c : topology.buses[b].boards) {
      ports_.push_back(std::make_unique<firmware_if::VirtualBusPort>(*buses_[b], c.name));
      board_ports.push_back(ports_.back().get());
    }
    spare_ports_.push_back(std::make_unique<firmware_if::VirtualBusPort>(*buses_[b], "spare"));
  }
  PlantNodeConfig pc;
  pc.sim = config.loop.sim;
  pc.sensors = config.loop.sensors;
  pc.boards = config.boards;
  if (config.node.crane.enabled) {
    pc.start_hanging = hanging_plant_config().start_hanging;
    pc.start_hanging.clearance_m = config.crane_clearance_m;
    pc.sim.crane.slack_margin_m = config.crane_slack_margin_m;
  }
  lowering_mps_ = config.crane_lowering_mps;
  hook_ = config.hook;
  plant_ = std::make_unique<PlantNode>(topology, board_ports, plant, pc);
  node_ = std::make_unique<ControllerNode>(topology, host_ports, model::icub_model(),
                                           config.loop.controller, config.node);

  // The start-up: the boards' (about a dozen periods); with the crane start-up also homing,
  // calibration, the lowering and the switch to torque (a few seconds).
  const double timeout_s = config.node.crane.enabled ? config.startup_timeout_s : 5.0;
  const auto max_cycles = static_cast<std::int64_t>(timeout_s / config.loop.controller.period_s);
  if (!config.run_startup) return;
  for (std::int64_t k = 0; k < max_cycles; ++k) {
    if (static_cast<int>(node_->state()) >= static_cast<int>(NodeState::kRunning)) break;
    cycle();
  }
  if (node_->state() != NodeState::kRunning) {
    throw std::runtime_error(std::string("CAN start-up failed (") +
                             node_state_name(node_->state()) + "): " + node_->error());
  }
}

void CanLoop::cycle() noexcept {
  const std::int64_t t_ns = cycle_ * period_ns_;
  const double t = static_cast<double>(t_ns) * 1e-9;
  if (hook_ != nullptr) hook_->before_period(*this, t);
  const NodeState before = node_->state();
  if (before == NodeState::kAwaitingGround && !lowering_) {
    lowering_ = plant_->lower_crane(lowering_mps_);  // the operator
  }
  plant_->begin_period(t);
  for (auto& b : buses_) b->advance_to(t_ns + read_at_ns_);
  if (skip_host_ > 0) {
    --skip_host_;
    ++host_skipped_;
  } else {
    node_->cycle(t);
  }
  for (auto& b : buses_) b->advance_to(t_ns + period_ns_);
  ++cycle_;
  plant_->end_period(static_cast<double>(cycle_ * period_ns_) * 1e-9);
  if (node_->state() != before && static_cast<std::size_t>(before) < phase_end_s_.size()) {
    phase_end_s_[static_cast<std::size_t>(before)] = plant_->time_s();
  }
  if (hook_ != nullptr) hook_->after_period(*this, t);
}

const control::Command& CanLoop::step() noexcept {
  cycle();
  return node_->command();
}

void CanLoop::flush_candump(std::ostream& out) {
  if (candump_) candump_->write(out);
}

std::uint64_t CanLoop::candump_overwritten() const noexcept {
  return candump_ ? candump_->overwritten() : 0;
}

}  // namespace icub::hil
