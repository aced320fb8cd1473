// What joins the two processes of SIL modes 2-4 (hil/sil/sil_modes.hpp) besides the CAN buses:
//
// - paced (modes 2 and 3): the controller's supervisor link (hil/runtime/supervisor_link.hpp,
//   "/<session>-supervisor", created by the plant): the plant publishes its time grid, requests
//   one-foot balance at the experiment's time and, once it has judged, the stop (supported);
//   the controller (icub-controller) publishes its status after every cycle.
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
#include "hil/runtime/supervisor_link.hpp"

namespace icub::hil {

inline constexpr int kSilMaxBuses = 16;

// The plant's judgement, carried to the controller in lockstep (paced, the plant asks the
// controller through its supervisor link to stop, supported).
enum class PlantVerdict : std::uint32_t { kRunning = 0, kRecovered = 1, kNotRecovered = 2 };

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
  [[nodiscard]] bool send(const void* message, std::size_t bytes) noexcept;
  [[nodiscard]] bool receive(void* message, std::size_t bytes, int timeout_ms) noexcept;
  const char* error() const noexcept { return error_; }

 private:
  int fd_;
  const char* error_ = "";
};

class CountingTransport final : public firmware_if::CanTransport {
 public:
  // fd: the descriptor to poll for wait_received (-1: none, wait_received only drains).
  CountingTransport(firmware_if::CanTransport& inner, int fd) : inner_(&inner), fd_(fd) {}
  [[nodiscard]] int send(std::span<const firmware_if::CanFrame> frames) noexcept override;
  int receive(std::span<firmware_if::CanFrame> out) noexcept override;
  firmware_if::TransportStatus status() const noexcept override { return inner_->status(); }

  // Receives (keeping the frames) until received() >= total or timeout_ms; false on the timeout.
  [[nodiscard]] bool wait_received(std::uint64_t total, int timeout_ms) noexcept;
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
