// A CAN bus in user space, for machines whose kernel has no CAN (docs/design.md, CAN). Nodes
// attach; a frame occupies the bus for its worst-case wire time at the configured bitrate
// (worst_case_frame_bits, the same length the bus-load tool budgets) and then reaches every other
// node, stamped with the end of its transmission; when several nodes have a frame waiting, the
// lowest identifier wins (arbitration) and the others wait and count a lost arbitration. Unlike
// vcan, which has neither bit timing nor arbitration, it models the bus budget.
//
// Time is the caller's: advance_to(t) runs the bus up to t (lockstep with the simulator). Each
// node's transmit queue is FIFO (a controller with one transmit buffer behind the kernel's
// queue). Attaching allocates (configure time); everything else is noexcept and heap-free.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware_if/can_frame.hpp"
#include "firmware_if/transport.hpp"

namespace icub::firmware_if {

struct VirtualBusConfig {
  double bitrate_bps = 1e6;
  int tx_queue_frames = 64;   // per node (SocketCAN's default txqueuelen is 10; CAN PCs use more)
  int rx_queue_frames = 512;  // per node
};

// Sees every frame when its transmission ends (logging, measurements). Called from advance_to.
class BusObserver {
 public:
  virtual ~BusObserver() = default;
  virtual void on_frame(const CanFrame& frame, int sender, std::int64_t start_ns,
                        std::int64_t end_ns) noexcept = 0;
};

// A fixed-capacity FIFO of frames (storage allocated once).
class FrameRing {
 public:
  explicit FrameRing(int capacity = 0) : slots_(static_cast<std::size_t>(capacity)) {}
  [[nodiscard]] bool push(const CanFrame& f) noexcept;
  [[nodiscard]] bool pop(CanFrame& f) noexcept;
  const CanFrame& front() const noexcept { return slots_[head_]; }
  bool empty() const noexcept { return size_ == 0; }
  int size() const noexcept { return static_cast<int>(size_); }
  int capacity() const noexcept { return static_cast<int>(slots_.size()); }
  void clear() noexcept { head_ = size_ = 0; }

 private:
  std::vector<CanFrame> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

class VirtualBus {
 public:
  static constexpr int kMaxNodes = 32;

  explicit VirtualBus(const VirtualBusConfig& config = {});
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;

  // Configure time: a new node, its index. Throws std::length_error beyond kMaxNodes.
  int attach(const std::string& name);
  int num_nodes() const noexcept { return static_cast<int>(nodes_.size()); }
  const std::string& node_name(int node) const {
    return nodes_[static_cast<std::size_t>(node)].name;
  }

  // Runs the bus until t_ns (>= now): transmissions that end by t_ns are delivered.
  void advance_to(std::int64_t t_ns) noexcept;
  std::int64_t now_ns() const noexcept { return now_ns_; }

  // Node side (see VirtualBusPort). enqueue: queued at now_ns() (advance the bus to the present
  // first); frames queued at one instant contend at the next advance_to. False when the node's
  // transmit queue is full or the node is off the bus (counted in tx_dropped). receive: up to
  // out.size() frames, oldest first.
  [[nodiscard]] bool enqueue(int node, const CanFrame& frame) noexcept;
  int receive(int node, std::span<CanFrame> out) noexcept;
  TransportStatus node_status(int node) const noexcept;
  int pending_tx(int node) const noexcept;

  // Fault injection: a node off the bus sends nothing (its queued frames are discarded, later
  // ones refused) and reports bus_off; it still receives.
  void set_bus_off(int node, bool off) noexcept;

  // Wire time of a frame, ns.
  std::int64_t wire_time_ns(const CanFrame& frame) const noexcept;
  double bitrate_bps() const noexcept { return config_.bitrate_bps; }

  // Measurements since construction.
  std::int64_t busy_ns() const noexcept { return busy_ns_; }
  std::uint64_t frames_on_wire() const noexcept { return frames_; }
  std::uint64_t id_collisions() const noexcept { return collisions_; }

  void set_observer(BusObserver* observer) noexcept { observer_ = observer; }

 private:
  struct Node {
    std::string name;
    FrameRing tx, rx;
    TransportStatus status;
  };
  void start_next() noexcept;

  VirtualBusConfig config_;
  std::vector<Node> nodes_;
  std::int64_t now_ns_ = 0;
  bool in_flight_ = false;
  CanFrame flight_;
  int flight_sender_ = -1;
  std::int64_t flight_start_ns_ = 0;
  std::int64_t flight_end_ns_ = 0;
  std::int64_t busy_ns_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t collisions_ = 0;
  BusObserver* observer_ = nullptr;
};

// A node of a VirtualBus behind the transport interface.
class VirtualBusPort final : public CanTransport {
 public:
  VirtualBusPort(VirtualBus& bus, const std::string& name) : bus_(&bus), node_(bus.attach(name)) {}
  [[nodiscard]] int send(std::span<const CanFrame> frames) noexcept override;
  int receive(std::span<CanFrame> out) noexcept override { return bus_->receive(node_, out); }
  TransportStatus status() const noexcept override { return bus_->node_status(node_); }
  // The bus's time: frames are stamped with the end of their transmission on it.
  std::int64_t receive_clock_ns() const noexcept override { return bus_->now_ns(); }
  int node() const noexcept { return node_; }

 private:
  VirtualBus* bus_;
  int node_;
};

}  // namespace icub::firmware_if
