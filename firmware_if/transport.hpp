// One interface for every way frames reach a bus: SocketCAN on the robot and in the vcan guest,
// the user-space virtual bus elsewhere, and decorators (fault injection, logging) around either.
// Everything here is called from the tick: noexcept, no heap, never blocks.
#pragma once

#include <cstdint>
#include <limits>
#include <span>

#include "firmware_if/can_frame.hpp"

namespace icub::firmware_if {

// CanTransport::receive_clock_ns() of a transport whose frames carry no receive time.
inline constexpr std::int64_t kNoReceiveClock = std::numeric_limits<std::int64_t>::min();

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
  // Moves up to out.size() received frames into out, oldest first; returns the count. Each
  // frame's timestamp_ns is when it was received, on the clock of receive_clock_ns().
  virtual int receive(std::span<CanFrame> out) noexcept = 0;
  virtual TransportStatus status() const noexcept = 0;
  // That clock's present time, ns, read after receive(): now minus a frame's timestamp_ns is how
  // long the frame waited for the reader (RobotInterface::read compares it with its own time).
  // Its unit is the reader's second: a transport under a stretched wall clock divides by the
  // stretch. kNoReceiveClock: the frames carry no receive time the reader can use (each is
  // taken as received at the read).
  virtual std::int64_t receive_clock_ns() const noexcept { return kNoReceiveClock; }
};

}  // namespace icub::firmware_if
