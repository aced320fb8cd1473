// firmware_if/socketcan.hpp. On a kernel without CAN only the configure-time
// errors run; inside the QEMU guest (tests/vcan/, Debian's kernel with the vcan module) the
// vcan tests run too: set ICUB_VCAN to an interface that is up (the guest makes vcan0) and
// ICUB_VCAN_DOWN to one that exists but is down.
#include "firmware_if/socketcan.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <poll.h>
#include <stdexcept>
#include <string>
#include <thread>
#include <time.h>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/protocol.hpp"

namespace icub::firmware_if {
namespace {

std::string error_opening(const SocketCanConfig& c) {
  try {
    SocketCan s(c);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const char* vcan() { return std::getenv("ICUB_VCAN"); }

// Receives until n frames arrived or the timeout passed (vcan delivers at once, but an emulated
// guest's timers are slow: wait on the socket rather than sleep).
std::vector<CanFrame> receive_n(SocketCan& s, std::size_t n, int timeout_ms = 5000) {
  std::vector<CanFrame> got;
  std::vector<CanFrame> buf(128);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (got.size() < n && std::chrono::steady_clock::now() < end) {
    const int k = s.receive(buf);
    got.insert(got.end(), buf.begin(), buf.begin() + k);
    if (k == 0) {
      pollfd p{s.fd(), POLLIN, 0};
      ::poll(&p, 1, 100);
    }
  }
  return got;
}

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

TEST(SocketCan, ConfigureErrorsSayWhatIsWrong) {
  SocketCanConfig c;
  c.interface = "icubnope0";
  const std::string msg = error_opening(c);
  if (!kernel_has_can()) {
    EXPECT_EQ(msg.rfind("icubnope0: this kernel has no CAN support", 0), 0u) << msg;
    EXPECT_NE(msg.find("user-space virtual bus"), std::string::npos) << msg;
  } else {
    EXPECT_EQ(msg.rfind("icubnope0: no such network interface", 0), 0u) << msg;
    EXPECT_NE(msg.find("ip link add dev icubnope0 type vcan"), std::string::npos) << msg;
  }
  c.interface = "an_interface_name_too_long";
  EXPECT_NE(error_opening(c).find("an interface name of 1 to 15 characters"), std::string::npos);
  c.interface = "";
  EXPECT_NE(error_opening(c).find("(no interface)"), std::string::npos);
  c.interface = "vcan0";
  c.time_scale = 0.0;
  EXPECT_NE(error_opening(c).find("vcan0: time_scale: expected a finite number > 0"),
            std::string::npos)
      << error_opening(c);
}

TEST(SocketCan, DownInterfaceIsRefused) {
  const char* down = std::getenv("ICUB_VCAN_DOWN");
  if (down == nullptr || !kernel_has_can()) {
    GTEST_SKIP() << "the kernel has no CAN (runs in the vcan guest)";
  }
  SocketCanConfig c;
  c.interface = down;
  const std::string msg = error_opening(c);
  EXPECT_NE(msg.find("the interface is down (ip link set " + std::string(down) + " up"),
            std::string::npos)
      << msg;
}

TEST(SocketCan, BatchesArriveInOrderWithTimestamps) {
  if (vcan() == nullptr || !kernel_has_can()) {
    GTEST_SKIP() << "the kernel has no CAN (runs in the vcan guest)";
  }
  SocketCan a({vcan(), {}, {}, false, 0}), b({vcan(), {}, {}, false, 0});
  std::vector<CanFrame> sent;
  for (int k = 0; k < 150; ++k) {  // more than one sendmmsg batch
    sent.push_back(
        encode_joint_feedback(static_cast<std::uint8_t>(1 + k % 4), 0.01 * k, 0.0, 0.001 * k));
  }
  const std::int64_t before = realtime_ns();
  ASSERT_EQ(a.send(sent), 150);
  const std::vector<CanFrame> got = receive_n(b, 150);
  const std::int64_t after = realtime_ns();
  ASSERT_EQ(got.size(), 150u);
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k], sent[k]) << k;
    // The kernel's receive time (not necessarily monotonic across frames in an emulated guest).
    EXPECT_GE(got[k].timestamp_ns, before) << k;
    EXPECT_LE(got[k].timestamp_ns, after) << k;
  }
  EXPECT_EQ(a.status().sent, 150u);
  EXPECT_EQ(b.status().received, 150u);
  EXPECT_TRUE(receive_n(a, 1, 200).empty()) << "no own frames unless asked";
}

// How long a frame waited in the socket, on the receive clock: at least the time it was left
// there (a stalled reader), in the reader's seconds under a stretched clock. RobotInterface::read
// takes this wait off its own time (docs/FAULTS.md, backlog).
TEST(SocketCan, ReceiveTimesShowHowLongAFrameWaited) {
  if (vcan() == nullptr || !kernel_has_can()) {
    GTEST_SKIP() << "the kernel has no CAN (runs in the vcan guest)";
  }
  SocketCanConfig c;
  c.interface = vcan();
  SocketCan tx(c), rx(c);
  c.time_scale = 10.0;
  SocketCan stretched(c);
  const CanFrame f = encode_joint_feedback(2, 0.0, 0.0, 0.0);
  const std::int64_t sent = realtime_ns();
  ASSERT_EQ(tx.send({&f, 1}), 1);
  for (SocketCan* s : {&rx, &stretched}) {  // both have it queued (poll does not take it)
    pollfd p{s->fd(), POLLIN, 0};
    ASSERT_EQ(::poll(&p, 1, 5000), 1);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  std::vector<CanFrame> buf(4);
  ASSERT_EQ(rx.receive(buf), 1);
  const std::int64_t waited = rx.receive_clock_ns() - buf[0].timestamp_ns;
  ASSERT_EQ(stretched.receive(buf), 1);
  const std::int64_t waited_stretched = stretched.receive_clock_ns() - buf[0].timestamp_ns;
  const std::int64_t elapsed = realtime_ns() - sent;
  std::printf(
      "[socketcan] a frame left 30 ms in the socket: waited %.1f ms (%.2f ms at time "
      "scale 10), %.1f ms since the send\n",
      1e-6 * static_cast<double>(waited), 1e-6 * static_cast<double>(waited_stretched),
      1e-6 * static_cast<double>(elapsed));
  EXPECT_GE(waited, 30000000);
  EXPECT_LE(waited, elapsed);
  EXPECT_GE(waited_stretched, 3000000 - 1);
  EXPECT_LE(waited_stretched, elapsed / 10 + 1);
}

TEST(SocketCan, FiltersByIdentifierAndClass) {
  if (vcan() == nullptr || !kernel_has_can()) {
    GTEST_SKIP() << "the kernel has no CAN (runs in the vcan guest)";
  }
  SocketCan tx({vcan(), {}, {}, false, 0});
  SocketCan setpoints_only({vcan(), {0x10F}, {}, false, 0});
  SocketCan inertial({vcan(), {}, {5}, false, 0});  // class 5
  const std::vector<CanFrame> frames = {
      encode_torque_setpoints({1, 2, 3, 4}, {37, 37, 37, 37}), encode_joint_feedback(1, 0, 0, 0),
      encode_imu_quaternion(14, {1, 0, 0, 0}), encode_imu_vector(14, false, {0, 0, 0}),
      encode_motor_command(MotorCommand::kControllerRun, 3)};
  ASSERT_EQ(tx.send(frames), 5);
  std::vector<CanFrame> a = receive_n(setpoints_only, 1);
  std::vector<CanFrame> b = receive_n(inertial, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::vector<CanFrame> rest(16);
  EXPECT_EQ(setpoints_only.receive(rest), 0);
  EXPECT_EQ(inertial.receive(rest), 0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].id, 0x10F);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].id, 0x5E4);
  EXPECT_EQ(b[1].id, 0x5E0);
}

TEST(SocketCan, OwnFramesWhenAsked) {
  if (vcan() == nullptr || !kernel_has_can()) {
    GTEST_SKIP() << "the kernel has no CAN (runs in the vcan guest)";
  }
  SocketCan s({vcan(), {}, {}, true, 0});
  const CanFrame f = encode_motor_command(MotorCommand::kControllerIdle, 2);
  ASSERT_EQ(s.send({&f, 1}), 1);
  const std::vector<CanFrame> got = receive_n(s, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], f);
}

TEST(SocketCan, AFullReceiveQueueDropsAndCountsWithoutBlocking) {
  if (vcan() == nullptr || !kernel_has_can()) {
    GTEST_SKIP() << "the kernel has no CAN (runs in the vcan guest)";
  }
  SocketCan tx({vcan(), {}, {}, false, 0});
  SocketCan rx({vcan(), {}, {}, false, 4096});  // a tiny socket buffer that nobody reads
  std::vector<CanFrame> burst(64, encode_joint_feedback(1, 0, 0, 0));
  int accepted = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 100; ++k) accepted += tx.send(burst);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(accepted, 0);
  EXPECT_EQ(tx.status().sent + tx.status().tx_dropped, 6400u);
  std::vector<CanFrame> buf(64);
  int got = 0;
  for (int k; (k = rx.receive(buf)) > 0;) got += k;
  EXPECT_LT(got, accepted) << "the small receive buffer overflowed";
  // The kernel reports its drop count with the frames queued after the drops (SO_RXQ_OVFL).
  const CanFrame probe = encode_motor_command(MotorCommand::kControllerRun, 1);
  ASSERT_EQ(tx.send({&probe, 1}), 1);
  ASSERT_EQ(receive_n(rx, 1).size(), 1u);
  EXPECT_EQ(rx.status().rx_dropped, static_cast<std::uint64_t>(accepted - got))
      << "every frame the receiver did not get is counted";
  std::printf(
      "[socketcan] 6400 frames sent in %.1f ms (%d accepted), %d received, %llu dropped at the "
      "receiver\n",
      ms, accepted, got, static_cast<unsigned long long>(rx.status().rx_dropped));
}

}  // namespace
}  // namespace icub::firmware_if
