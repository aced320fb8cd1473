// Faults on the frames through a transport, for the fault-injection tests and scenarios: random
// and burst loss, delay, duplication, corrupted payload, wrong DLC, a silenced node; and a
// babbling node that floods the bus with high-priority frames. A decorator around any
// CanTransport (the virtual bus's ports, SocketCAN), deterministic for a seed, heap-free.
//
// "Cycles" are calls of receive() (the host and the boards call it once per period), so loss
// bursts and delays are counted in control periods. Send-side faults apply to each send() call.
// Several sets of faults may act at once on each side (each switched on and off by itself, as
// fault scenarios do); a frame goes through every set in turn.
//
// A late frame is late on its way to the receiver, not in its queue: when it comes out, its
// receive time (CanFrame::timestamp_ns) moves on by the time it was held, as the kernel would
// have stamped it then. Frames held only because receive()'s output was full keep their stamp.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "firmware_if/transport.hpp"
#include "firmware_if/virtual_bus.hpp"

namespace icub::hil {

struct FrameFaults {
  // Which frames: (id & id_mask) == id_match (default: all).
  std::uint16_t id_mask = 0;
  std::uint16_t id_match = 0;
  double drop_probability = 0.0;  // each frame, independently
  int burst_period_cycles = 0;    // > 0: every this many cycles ...
  int burst_length_cycles = 0;    // ... every matching frame is lost for this many cycles
  int delay_cycles = 0;           // receive side: frames come this many cycles late
  double duplicate_probability = 0.0;
  double corrupt_probability = 0.0;    // one payload bit flipped
  double wrong_dlc_probability = 0.0;  // the DLC changed to another value 0..8
  bool silent = false;                 // every matching frame lost

  bool any() const noexcept {
    return drop_probability > 0 || burst_period_cycles > 0 || delay_cycles > 0 ||
           duplicate_probability > 0 || corrupt_probability > 0 || wrong_dlc_probability > 0 ||
           silent;
  }
  bool selects(const firmware_if::CanFrame& f) const noexcept {
    return (f.id & id_mask) == id_match;
  }
};

// The sets of faults on one side of a transport.
struct FaultSets {
  static constexpr int kMax = 4;
  std::array<FrameFaults, kMax> sets{};
  std::array<bool, kMax> used{};
  bool any() const noexcept {
    for (int k = 0; k < kMax; ++k) {
      if (used[static_cast<std::size_t>(k)] && sets[static_cast<std::size_t>(k)].any()) {
        return true;
      }
    }
    return false;
  }
  // The longest delay of the sets that select f (0: none).
  int delay_cycles(const firmware_if::CanFrame& f) const noexcept;
};

struct FaultCounters {
  std::uint64_t dropped = 0;
  std::uint64_t delayed = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t wrong_dlc = 0;
};

class FaultInjectingTransport final : public firmware_if::CanTransport {
 public:
  // inner must outlive this. delay_capacity: frames held for delay_cycles (allocated here).
  FaultInjectingTransport(firmware_if::CanTransport& inner, std::uint64_t seed = 1,
                          int delay_capacity = 4096);

  // Runtime changes (a scenario switching a fault on at t): noexcept, no heap.
  // add_*: one more set, on top of those acting; returns its handle (-1: FaultSets::kMax sets
  // act already, nothing added). remove_*: that set only (a handle < 0 is ignored).
  [[nodiscard]] int add_receive_faults(const FrameFaults& f) noexcept { return add(rx_, f); }
  [[nodiscard]] int add_send_faults(const FrameFaults& f) noexcept { return add(tx_, f); }
  void remove_receive_faults(int handle) noexcept { remove(rx_, handle); }
  void remove_send_faults(int handle) noexcept { remove(tx_, handle); }
  // Every set replaced by f alone.
  void set_receive_faults(const FrameFaults& f) noexcept { set(rx_, f); }
  void set_send_faults(const FrameFaults& f) noexcept { set(tx_, f); }
  const FaultSets& receive_faults() const noexcept { return rx_; }
  const FaultSets& send_faults() const noexcept { return tx_; }

  [[nodiscard]] int send(std::span<const firmware_if::CanFrame> frames) noexcept override;
  int receive(std::span<firmware_if::CanFrame> out) noexcept override;
  firmware_if::TransportStatus status() const noexcept override { return inner_->status(); }
  std::int64_t receive_clock_ns() const noexcept override { return inner_->receive_clock_ns(); }

  const FaultCounters& receive_counters() const noexcept { return rx_count_; }
  const FaultCounters& send_counters() const noexcept { return tx_count_; }
  std::uint64_t cycles() const noexcept { return cycle_; }  // receive() calls so far

 private:
  static int add(FaultSets& s, const FrameFaults& f) noexcept;
  static void remove(FaultSets& s, int handle) noexcept;
  static void set(FaultSets& s, const FrameFaults& f) noexcept;
  // Applies every set to frame: false when it is lost; may set duplicate.
  [[nodiscard]] bool apply(const FaultSets& s, FaultCounters& c, firmware_if::CanFrame& frame,
                           bool& duplicate) noexcept;
  [[nodiscard]] bool apply(const FrameFaults& f, FaultCounters& c, firmware_if::CanFrame& frame,
                           bool& duplicate) noexcept;
  bool chance(double p) noexcept;

  firmware_if::CanTransport* inner_;
  FaultSets rx_, tx_;
  FaultCounters rx_count_, tx_count_;
  std::mt19937_64 rng_;
  std::uint64_t cycle_ = 0;
  struct Held {
    firmware_if::CanFrame frame;
    std::uint64_t due_cycle;
    std::int64_t held_clock_ns;  // the inner clock when it was held (kNoReceiveClock: not late)
  };
  std::vector<Held> held_;  // FIFO ring of delayed frames, capacity fixed at construction
  std::size_t held_head_ = 0, held_size_ = 0;
  std::array<firmware_if::CanFrame, 64> scratch_{};
};

// A node that floods its bus: each cycle() queues `frames_per_cycle` frames with identifier `id`
// (0x000 wins every arbitration), as a babbling, broken board would.
class BabblingNode {
 public:
  BabblingNode(firmware_if::CanTransport& port, std::uint16_t id = 0x000,
               int frames_per_cycle = 16) noexcept
      : port_(&port), frames_per_cycle_(frames_per_cycle) {
    frame_.id = id;
    frame_.dlc = 8;
    frame_.data.fill(0xA5);
  }
  void cycle() noexcept {
    // A babbler does not care which of its frames go out.
    for (int k = 0; k < frames_per_cycle_; ++k) (void)port_->send({&frame_, 1});
  }

 private:
  firmware_if::CanTransport* port_;
  firmware_if::CanFrame frame_;
  int frames_per_cycle_;
};

}  // namespace icub::hil
