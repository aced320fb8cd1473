// One interface for every way frames reach a bus: SocketCAN on the robot and in the vcan guest,
// the user-space virtual bus elsewhere, and decorators (fault injection, logging) around either.
// Everything here is called from the tick: noexcept, no heap, never blocks.
#pragma once

#include <cstdint>
#include <span>

#include "firmware_if/can_frame.hpp"

namespace icub::firmware_if {

// Counters and error state of one transport (cumulative since it was opened).
struct TransportStatus {
  bool bus_off = false;          // the controller left the bus (no transmission possible)
  bool error_passive = false;    // error counters above 127
  std::uint64_t sent = 0;        // frames accepted by send()
  std::uint64_t received = 0;    // frames returned by receive()
  std::uint64_t tx_dropped = 0;  // frames send() could not queue (queue full, ENOBUFS)
  std::uint64_t rx_dropped = 0;  // frames lost because the receive queue was full
  std::uint64_t lost_arbitration = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t unsupported = 0;  // extended, remote or oversized frames dropped on receive
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  // Queues frames for transmission in order; returns how many were queued (the rest are counted
  // in tx_dropped and not retried).
  [[nodiscard]] virtual int send(std::span<const CanFrame> frames) noexcept = 0;
  // Moves up to out.size() received frames into out, oldest first; returns the count.
  virtual int receive(std::span<CanFrame> out) noexcept = 0;
  virtual TransportStatus status() const noexcept = 0;
};

}  // namespace icub::firmware_if
