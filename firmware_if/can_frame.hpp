// A classical CAN frame with an 11-bit identifier, and the iCub-style split of that identifier
// (firmware_if/PROTOCOL.md section 1). Plain data: no transport, no I/O.
#pragma once

#include <array>
#include <cstdint>

namespace icub::firmware_if {

inline constexpr std::uint16_t kMaxStandardId = 0x7FF;
inline constexpr int kMaxDataBytes = 8;

// One frame as every transport carries it. Extended (29-bit) and remote frames are not part of
// the protocol; transports drop them and count them (firmware_if/PROTOCOL.md section 1).
struct CanFrame {
  std::uint16_t id = 0;  // 11-bit identifier, 0..0x7FF
  std::uint8_t dlc = 0;  // data length, 0..8
  std::array<std::uint8_t, kMaxDataBytes> data{};
  std::int64_t timestamp_ns = 0;  // receive time (transport clock); 0 when not received

  friend bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
    if (a.id != b.id || a.dlc != b.dlc) return false;
    for (int i = 0; i < a.dlc && i < kMaxDataBytes; ++i) {
      if (a.data[static_cast<std::size_t>(i)] != b.data[static_cast<std::size_t>(i)]) return false;
    }
    return true;  // the timestamp and bytes past the DLC are not the frame's content
  }
};

// Bits 10..8 of the identifier.
enum class MessageClass : std::uint8_t {
  kPollingMotorControl = 0,
  kPeriodicMotorControl = 1,
  kPollingAnalogSensor = 2,
  kPeriodicAnalogSensor = 3,
  kPeriodicInertial = 5,
  kBootloader = 7,
};

// Addresses (bits 7..4 source; bits 3..0 destination of polling messages).
inline constexpr std::uint8_t kHostAddress = 0;
inline constexpr std::uint8_t kBroadcastAddress = 15;
inline constexpr std::uint8_t kMaxBoardAddress = 14;

struct CanId {
  std::uint8_t message_class = 0;  // 0..7 (MessageClass when known)
  std::uint8_t source = 0;         // 0..15
  std::uint8_t low = 0;            // 0..15: destination (polling) or message type (periodic)
};

// The identifier of (class, source, destination-or-type); the fields are masked to their widths.
constexpr std::uint16_t make_can_id(MessageClass c, std::uint8_t source,
                                    std::uint8_t low) noexcept {
  return static_cast<std::uint16_t>(((static_cast<unsigned>(c) & 0x7u) << 8) |
                                    ((source & 0xFu) << 4) | (low & 0xFu));
}

constexpr CanId split_can_id(std::uint16_t id) noexcept {
  return {static_cast<std::uint8_t>((id >> 8) & 0x7u), static_cast<std::uint8_t>((id >> 4) & 0xFu),
          static_cast<std::uint8_t>(id & 0xFu)};
}

// Worst-case bits on the wire of a classical 11-bit frame with `data_bytes` bytes, bit stuffing,
// CRC delimiter, ACK, EOF and interframe space included (docs/design.md, CAN):
// 34 + 8 s + 13 + floor((34 + 8 s - 1) / 4), i.e. 55 + 10 s rounded down: 135 bits for 8 bytes.
constexpr int worst_case_frame_bits(int data_bytes) noexcept {
  const int stuffed_region = 34 + 8 * data_bytes;  // SOF to CRC, the bits stuffing applies to
  return stuffed_region + 13 + (stuffed_region - 1) / 4;
}

}  // namespace icub::firmware_if
