// Linux SocketCAN (AF_CAN, CAN_RAW) behind the transport interface: the robot's CAN interfaces
// and vcan. The only code that includes <linux/can.h>. Opening (configure time) validates the
// interface and throws std::runtime_error saying what is wrong and what to do; send() and
// receive() are non-blocking batches (sendmmsg / recvmmsg with MSG_DONTWAIT) on preallocated
// buffers: a full transmit queue (ENOBUFS, EAGAIN) drops and counts, it never blocks the tick.
// Error frames (bus-off, error-passive, lost arbitration, controller problems) become status;
// rx_dropped is the kernel's count of frames the socket's full buffer lost (SO_RXQ_OVFL), as
// reported with the last frame received (the kernel attaches it to frames queued after losses).
// Each received frame carries the kernel's receive time (SO_TIMESTAMPNS: software, taken when
// the frame reached the socket layer, CLOCK_REALTIME), read from recvmmsg's control messages
// into preallocated buffers; receive_clock_ns() is the same clock, so that the reader sees how
// long a frame waited in the socket (a stalled process). CLOCK_REALTIME is the only clock the
// kernel stamps CAN frames with: the control PC must slew its clock, never step it, while the
// controller runs (a step of more than the silence allowance would read as silence).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware_if/transport.hpp"

namespace icub::firmware_if {

struct SocketCanConfig {
  std::string interface;  // can0, vcan0, ...
  // Receive only these identifiers (exact 11-bit matches); empty: everything.
  std::vector<std::uint16_t> accept_ids;
  // Receive whole classes: identifier bits 10..8 (0..7); combined with accept_ids.
  std::vector<std::uint8_t> accept_classes;
  bool receive_own = false;      // CAN_RAW_RECV_OWN_MSGS (tests on one socket pair)
  int receive_buffer_bytes = 0;  // > 0: SO_RCVBUF
  // Wall-clock time per reader time (the runner's time_scale, >= 1 under a stretched clock):
  // receive times and receive_clock_ns() run this much slower than the wall clock, so that a
  // frame's wait is in the reader's seconds.
  double time_scale = 1.0;
};

class SocketCan final : public CanTransport {
 public:
  static constexpr int kBatch = 64;  // frames per sendmmsg / recvmmsg

  explicit SocketCan(const SocketCanConfig& config);
  ~SocketCan() override;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  [[nodiscard]] int send(std::span<const CanFrame> frames) noexcept override;
  // Frames carry the kernel's receive time (SO_TIMESTAMPNS, CLOCK_REALTIME, scaled by
  // time_scale) in timestamp_ns; 0 when the kernel attached none.
  int receive(std::span<CanFrame> out) noexcept override;
  TransportStatus status() const noexcept override { return status_; }
  std::int64_t receive_clock_ns() const noexcept override;

  const std::string& interface() const noexcept { return config_.interface; }
  int fd() const noexcept { return fd_; }

 private:
  struct Buffers;  // the kernel structures, kept out of this header
  // A CLOCK_REALTIME time on the reader's clock: origin_ns_ + (t - origin_ns_) / time_scale.
  std::int64_t scaled(std::int64_t realtime_ns) const noexcept;
  SocketCanConfig config_;
  std::int64_t origin_ns_ = 0;  // CLOCK_REALTIME when opened
  int fd_ = -1;
  TransportStatus status_;
  Buffers* buffers_ = nullptr;
};

// Whether this kernel can open a CAN_RAW socket at all (false on a kernel without AF_CAN; true in
// the vcan guest and on the robot).
bool kernel_has_can() noexcept;

}  // namespace icub::firmware_if
