// Linux SocketCAN (AF_CAN, CAN_RAW) behind the transport interface: the robot's CAN interfaces
// and vcan. The only code that includes <linux/can.h>. Opening (configure time) validates the
// interface and throws std::runtime_error saying what is wrong and what to do; send() and
// receive() are non-blocking batches (sendmmsg / recvmmsg with MSG_DONTWAIT) on preallocated
// buffers: a full transmit queue (ENOBUFS, EAGAIN) drops and counts, it never blocks the tick.
// Error frames (bus-off, error-passive, lost arbitration, controller problems) become status;
// rx_dropped is the kernel's count of frames the socket's full buffer lost (SO_RXQ_OVFL), as
// reported with the last frame received (the kernel attaches it to frames queued after losses).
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
};

class SocketCan final : public CanTransport {
 public:
  static constexpr int kBatch = 64;  // frames per sendmmsg / recvmmsg

  explicit SocketCan(const SocketCanConfig& config);
  ~SocketCan() override;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  [[nodiscard]] int send(std::span<const CanFrame> frames) noexcept override;
  // Frames carry the kernel's receive time (SO_TIMESTAMPNS, CLOCK_REALTIME) in timestamp_ns.
  int receive(std::span<CanFrame> out) noexcept override;
  TransportStatus status() const noexcept override { return status_; }

  const std::string& interface() const noexcept { return config_.interface; }
  int fd() const noexcept { return fd_; }

 private:
  struct Buffers;  // the kernel structures, kept out of this header
  SocketCanConfig config_;
  int fd_ = -1;
  TransportStatus status_;
  Buffers* buffers_ = nullptr;
};

// Whether this kernel can open a CAN_RAW socket at all (false on a kernel without AF_CAN; true in
// the vcan guest and on the robot).
bool kernel_has_can() noexcept;

}  // namespace icub::firmware_if
