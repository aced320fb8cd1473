// libFuzzer target for firmware_if::decode (run by protocol_fuzz_test.sh under ASan and UBSan).
// Input: identifier (2 bytes LE, 12 bits kept so that out-of-range identifiers occur), DLC
// (1 byte, 4 bits kept: 9-15 occur), then the data bytes. Besides not crashing, a frame that
// decodes re-encodes from its decoded values to the same bytes, for the fixed-layout messages.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware_if/protocol.hpp"

using namespace icub::firmware_if;

namespace {

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "protocol_fuzz: %s\n", what);
    std::abort();
  }
}

bool same_bytes(const CanFrame& a, const CanFrame& b, int n) {
  return a.id == b.id &&
         std::memcmp(a.data.data(), b.data.data(), static_cast<std::size_t>(n)) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  CanFrame f;
  f.id = static_cast<std::uint16_t>((data[0] | (data[1] << 8)) & 0xFFF);
  f.dlc = static_cast<std::uint8_t>(data[2] & 0xF);
  const std::size_t n = std::min<std::size_t>(size - 3, kMaxDataBytes);
  std::memcpy(f.data.data(), data + 3, n);

  DecodeCounters counters;
  Message m;
  const DecodeStatus s = decode(f, m, counters);
  require(static_cast<int>(s) < kNumDecodeStatuses, "status out of its enum");
  require(counters.total() == 1 && counters.rejected() == (s == DecodeStatus::kOk ? 0u : 1u),
          "counters disagree with the status");
  if (f.id > kMaxStandardId || f.dlc > kMaxDataBytes) {
    require(s == DecodeStatus::kUnsupportedFrame, "an unsupported frame decoded");
  }
  if (s != DecodeStatus::kOk) return 0;
  require(static_cast<int>(m.kind) < kNumMessageKinds, "kind out of its enum");
  require(m.source == split_can_id(f.id).source, "source differs from the identifier's");

  switch (m.kind) {
    case MessageKind::kJointFeedback:
      require(
          same_bytes(encode_joint_feedback(m.source, m.torque_Nm, m.velocity_radps, m.position_rad),
                     f, 8),
          "joint feedback does not re-encode to its bytes");
      break;
    case MessageKind::kJointStatus:
      require(same_bytes(encode_joint_status(m.source, m.control_mode, m.encoder_state, m.pwm,
                                             m.fault_word),
                         f, 8),
              "STATUS does not re-encode to its bytes");
      break;
    case MessageKind::kImuGyro:
    case MessageKind::kImuAccelerometer:
      require(same_bytes(encode_imu_vector(m.source, m.kind == MessageKind::kImuAccelerometer,
                                           {m.imu[0], m.imu[1], m.imu[2]}),
                         f, 6),
              "IMU vector does not re-encode to its bytes");
      break;
    case MessageKind::kImuQuaternion:
      require(same_bytes(encode_imu_quaternion(m.source, m.imu), f, 8),
              "quaternion does not re-encode to its bytes");
      break;
    case MessageKind::kFtForce:
    case MessageKind::kFtTorque: {
      const std::array<double, 3> v = {ft_from_raw(m.ft_raw[0], 100.0),
                                       ft_from_raw(m.ft_raw[1], 100.0),
                                       ft_from_raw(m.ft_raw[2], 100.0)};
      require(same_bytes(encode_ft(m.source, m.kind == MessageKind::kFtTorque, v, 100.0), f, 6),
              "F/T channels do not re-encode to their bytes");
      break;
    }
    case MessageKind::kPositionMove:
      require(m.velocity_radps > 0.0, "POSITION_MOVE decoded with a speed <= 0");
      if (m.source == kHostAddress) {
        require(same_bytes(
                    encode_position_move(m.destination, m.position_rad, m.velocity_radps, m.axis),
                    f, 7),
                "POSITION_MOVE does not re-encode to its bytes");
      }
      break;
    default:
      break;
  }
  return 0;
}
