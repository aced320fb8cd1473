#include "firmware_if/virtual_bus.hpp"

#include <cmath>
#include <stdexcept>

namespace icub::firmware_if {

bool FrameRing::push(const CanFrame& f) noexcept {
  if (size_ == slots_.size()) return false;
  slots_[(head_ + size_) % slots_.size()] = f;
  ++size_;
  return true;
}

bool FrameRing::pop(CanFrame& f) noexcept {
  if (size_ == 0) return false;
  f = slots_[head_];
  head_ = (head_ + 1) % slots_.size();
  --size_;
  return true;
}

VirtualBus::VirtualBus(const VirtualBusConfig& config) : config_(config) {
  if (!(config.bitrate_bps > 0.0) || config.bitrate_bps > 1e6 || config.tx_queue_frames < 1 ||
      config.rx_queue_frames < 1) {
    throw std::invalid_argument(
        "VirtualBusConfig: bitrate_bps in (0, 1e6], tx_queue_frames and rx_queue_frames >= 1");
  }
  nodes_.reserve(kMaxNodes);  // attach() never moves the nodes, so ports may keep indices
}

int VirtualBus::attach(const std::string& name) {
  if (nodes_.size() >= static_cast<std::size_t>(kMaxNodes)) {
    throw std::length_error("VirtualBus: more than " + std::to_string(kMaxNodes) +
                            " nodes (attaching '" + name + "')");
  }
  nodes_.push_back(
      {name, FrameRing(config_.tx_queue_frames), FrameRing(config_.rx_queue_frames), {}});
  return static_cast<int>(nodes_.size()) - 1;
}

std::int64_t VirtualBus::wire_time_ns(const CanFrame& frame) const noexcept {
  return std::llround(worst_case_frame_bits(frame.dlc) * 1e9 / config_.bitrate_bps);
}

bool VirtualBus::enqueue(int node, const CanFrame& frame) noexcept {
  Node& n = nodes_[static_cast<std::size_t>(node)];
  if (n.status.bus_off || !n.tx.push(frame)) {
    ++n.status.tx_dropped;
    return false;
  }
  ++n.status.sent;
  return true;
}

int VirtualBus::receive(int node, std::span<CanFrame> out) noexcept {
  Node& n = nodes_[static_cast<std::size_t>(node)];
  int k = 0;
  while (k < static_cast<int>(out.size()) && n.rx.pop(out[static_cast<std::size_t>(k)])) ++k;
  n.status.received += static_cast<std::uint64_t>(k);
  return k;
}

TransportStatus VirtualBus::node_status(int node) const noexcept {
  return nodes_[static_cast<std::size_t>(node)].status;
}

int VirtualBus::pending_tx(int node) const noexcept {
  return nodes_[static_cast<std::size_t>(node)].tx.size();
}

void VirtualBus::set_bus_off(int node, bool off) noexcept {
  Node& n = nodes_[static_cast<std::size_t>(node)];
  n.status.bus_off = off;
  if (off) n.tx.clear();
}

// Arbitration at now_ns_ among the heads of the transmit queues: the lowest identifier wins.
void VirtualBus::start_next() noexcept {
  int winner = -1;
  for (int i = 0; i < num_nodes(); ++i) {
    const Node& n = nodes_[static_cast<std::size_t>(i)];
    if (n.tx.empty()) continue;
    if (winner < 0 || n.tx.front().id < nodes_[static_cast<std::size_t>(winner)].tx.front().id) {
      winner = i;
    } else if (n.tx.front().id == nodes_[static_cast<std::size_t>(winner)].tx.front().id) {
      ++collisions_;  // two nodes sending one identifier: a design error the topology forbids
    }
  }
  if (winner < 0) return;
  for (int i = 0; i < num_nodes(); ++i) {
    Node& n = nodes_[static_cast<std::size_t>(i)];
    if (i != winner && !n.tx.empty()) ++n.status.lost_arbitration;
  }
  // The winner's queue is not empty: the pop succeeds.
  (void)nodes_[static_cast<std::size_t>(winner)].tx.pop(flight_);
  flight_sender_ = winner;
  flight_start_ns_ = now_ns_;
  flight_end_ns_ = now_ns_ + wire_time_ns(flight_);
  in_flight_ = true;
}

void VirtualBus::advance_to(std::int64_t t_ns) noexcept {
  // Frames queued since the last call contend now (they were queued at now_ns_).
  if (!in_flight_) start_next();
  while (in_flight_ && flight_end_ns_ <= t_ns) {
    now_ns_ = flight_end_ns_;
    busy_ns_ += flight_end_ns_ - flight_start_ns_;
    ++frames_;
    CanFrame delivered = flight_;
    delivered.timestamp_ns = flight_end_ns_;
    for (int i = 0; i < num_nodes(); ++i) {
      if (i == flight_sender_) continue;
      Node& n = nodes_[static_cast<std::size_t>(i)];
      if (!n.rx.push(delivered)) ++n.status.rx_dropped;
    }
    if (observer_ != nullptr) {
      observer_->on_frame(delivered, flight_sender_, flight_start_ns_, flight_end_ns_);
    }
    in_flight_ = false;
    start_next();
  }
  if (t_ns > now_ns_) now_ns_ = t_ns;
}

int VirtualBusPort::send(std::span<const CanFrame> frames) noexcept {
  int k = 0;
  for (const CanFrame& f : frames) k += bus_->enqueue(node_, f) ? 1 : 0;
  return k;
}

}  // namespace icub::firmware_if
