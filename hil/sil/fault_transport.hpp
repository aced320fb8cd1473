// Faults on the frames through a transport, for the fault-injection tests and scenarios: random
// and burst loss, delay, duplication, corrupted payload, wrong DLC, a silenced node; and a
// babbling node that floods the bus with high-priority frames. A decorator around any
// CanTransport (the virtual bus's ports, SocketCAN), deterministic for a seed, heap-free.
//
// "Cycles" are calls of receive() (the host and the boards call it once per period), so loss
// bursts and delays are counted in control periods. Send-side faults apply to each send() call.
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
  void set_receive_faults(const FrameFaults& f) noexcept { rx_ = f; }
  void set_send_faults(const FrameFaults& f) noexcept { tx_ = f; }
  const FrameFaults& receive_faults() const noexcept { return rx_; }
  const FrameFaults& send_faults() const noexcept { return tx_; }

  [[nodiscard]] int send(std::span<const firmware_if::CanFrame> frames) noexcept override;
  int receive(std::span<firmware_if::CanFrame> out) noexcept override;
  firmware_if::TransportStatus status() const noexcept override { return inner_->status(); }

  const FaultCounters& receive_counters() const noexcept { return rx_count_; }
  const FaultCounters& send_counters() const noexcept { return tx_count_; }
  std::uint64_t cycles() const noexcept { return cycle_; }  // receive() calls so far

 private:
  // Applies f to frame: false when it is lost; may set *duplicate.
  [[nodiscard]] bool apply(const FrameFaults& f, FaultCounters& c, firmware_if::CanFrame& frame,
                           bool& duplicate) noexcept;
  bool chance(double p) noexcept;

  firmware_if::CanTransport* inner_;
  FrameFaults rx_, tx_;
  FaultCounters rx_count_, tx_count_;
  std::mt19937_64 rng_;
  std::uint64_t cycle_ = 0;
  struct Held {
    firmware_if::CanFrame frame;
    std::uint64_t due_cycle;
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
