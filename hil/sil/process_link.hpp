// What joins the two processes of SIL modes 2-4 (hil/sil/sil_modes.hpp) besides the CAN buses:
//
// - SilStatusSegment: a tiny status channel in POSIX shared memory ("/<session>-status",
//   created by the plant): the plant publishes the common start time and, at the end, its
//   verdict; the controller publishes its node state, phase, faults and step target after every
//   cycle. Lock-free atomics, no system calls after set-up (real-time safe on both sides).
// - LockstepChannel: mode 4's handshake, fixed-size messages over a socketpair (blocking, with a
//   timeout; lockstep is for behaviour, not timing). Per cycle k:
//     plant:      begin_period(t_k) -> PlantToHost{k, frames its boards sent so far, per bus}
//     controller: waits until its sockets have received that many frames per bus, cycles
//                 (read -> update -> write) -> HostToPlant{k, frames the host sent so far, status}
//     plant:      waits until every board's socket has received the host's frames of its bus,
//                 end_period(t_k + T)
//   Cumulative counts, so replies sent during end_period are counted in the next cycle.
// - CountingTransport: a transport that counts what passed and can wait (poll) until a given
//   number of frames has been received, keeping them for the next receive().
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>

#include "firmware_if/transport.hpp"

namespace icub::hil {

inline constexpr int kSilMaxBuses = 16;

// What the controller tells the plant after each cycle.
struct ControllerStatus {
  std::uint32_t node_state = 0;  // hil::NodeState
  std::uint32_t phase = 0;       // control::Phase
  std::uint32_t faults = 0;
  std::uint32_t step_clamped = 0;
  double step_target_xy[2] = {0.0, 0.0};
  double capture_point_xy[2] = {0.0, 0.0};
  std::int64_t cycles = 0;  // cycles run
};

enum class PlantVerdict : std::uint32_t { kRunning = 0, kRecovered = 1, kNotRecovered = 2 };

class SilStatusSegment {
 public:
  // create: the plant (replaces a segment left by a crashed run); else attach, waiting up to
  // wait_s for the plant to have created it. Throws std::runtime_error naming the segment.
  SilStatusSegment(const std::string& session, bool create, double wait_s = 10.0);
  ~SilStatusSegment();
  SilStatusSegment(const SilStatusSegment&) = delete;
  SilStatusSegment& operator=(const SilStatusSegment&) = delete;

  // The plant, once configured: its first release (CLOCK_MONOTONIC), its simulated time then,
  // the period. The controller waits (up to wait_s) for it.
  void publish_start(std::int64_t start_ns, double t0_s, std::int64_t period_ns) noexcept;
  bool wait_start(double wait_s, std::int64_t& start_ns, double& t0_s,
                  std::int64_t& period_ns) const noexcept;

  // The plant's simulated time at the start of its current period (the controller's clock for
  // the experiment's one_foot_at_s, so that periods the plant missed do not shift it).
  void publish_plant_time(double t_s) noexcept;
  double plant_time() const noexcept;

  void publish_status(const ControllerStatus& s) noexcept;
  ControllerStatus status() const noexcept;
  void set_verdict(PlantVerdict v) noexcept;
  PlantVerdict verdict() const noexcept;
  void set_controller_done() noexcept;
  bool controller_done() const noexcept;

  const std::string& name() const noexcept { return name_; }

 private:
  struct Block;
  std::string name_;
  bool owner_;
  Block* block_ = nullptr;
};

struct PlantToHost {
  std::uint64_t cycle = 0;
  double t_s = 0.0;
  std::uint32_t verdict = 0;  // PlantVerdict
  std::uint32_t buses = 0;
  std::array<std::uint64_t, kSilMaxBuses> frames{};  // sent by the boards so far, per bus
};
struct HostToPlant {
  std::uint64_t cycle = 0;
  std::uint32_t done = 0;  // the node has stopped (or failed): the last message
  std::uint32_t buses = 0;
  std::array<std::uint64_t, kSilMaxBuses> frames{};  // sent by the host so far, per bus
  ControllerStatus status;
};

class LockstepChannel {
 public:
  explicit LockstepChannel(int fd) : fd_(fd) {}
  // False on a closed peer, an error or the timeout (error() says which).
  bool send(const void* message, std::size_t bytes) noexcept;
  bool receive(void* message, std::size_t bytes, int timeout_ms) noexcept;
  const char* error() const noexcept { return error_; }

 private:
  int fd_;
  const char* error_ = "";
};

class CountingTransport final : public firmware_if::CanTransport {
 public:
  // fd: the descriptor to poll for wait_received (-1: none, wait_received only drains).
  CountingTransport(firmware_if::CanTransport& inner, int fd) : inner_(&inner), fd_(fd) {}
  int send(std::span<const firmware_if::CanFrame> frames) noexcept override;
  int receive(std::span<firmware_if::CanFrame> out) noexcept override;
  firmware_if::TransportStatus status() const noexcept override { return inner_->status(); }

  // Receives (keeping the frames) until received() >= total or timeout_ms; false on the timeout.
  bool wait_received(std::uint64_t total, int timeout_ms) noexcept;
  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t received() const noexcept { return received_; }

 private:
  firmware_if::CanTransport* inner_;
  int fd_;
  std::uint64_t sent_ = 0, received_ = 0;
  static constexpr std::size_t kKeep = 512;
  std::array<firmware_if::CanFrame, kKeep> kept_{};
  std::size_t head_ = 0, count_ = 0;
};

// Sleeps until an absolute CLOCK_MONOTONIC time (resumed after signals).
void sleep_until_ns(std::int64_t t_ns) noexcept;

}  // namespace icub::hil
