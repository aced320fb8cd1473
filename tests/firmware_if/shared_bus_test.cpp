// firmware_if/shared_bus.hpp: a remote node in another process (fork) exchanges frames with a
// node of the host's bus, with the host's wire time and arbitration; attach errors name the
// segment and the node; full rings drop and count; the ring itself under two threads.
#include "firmware_if/shared_bus.hpp"

#include <chrono>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "firmware_if/protocol.hpp"

namespace icub::firmware_if {
namespace {

std::string segment(const char* what) {
  return "/icub-test-" + std::string(what) + "-" + std::to_string(::getpid());
}

TEST(SharedBus, EchoAcrossProcesses) {
  const std::string name = segment("echo");
  SharedBusHost host(name, {}, {"controller"});
  VirtualBusPort board(host.bus(), "board");
  constexpr int kFrames = 200;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The remote: answers every feedback frame with a setpoint frame carrying its position.
    int code = 1;
    try {
      SharedBusPort port(name, "controller");
      int answered = 0;
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      std::vector<CanFrame> in(16);
      while (answered < kFrames && std::chrono::steady_clock::now() < end) {
        const int n = port.receive(in);
        for (int i = 0; i < n; ++i) {
          Message m;
          if (decode(in[static_cast<std::size_t>(i)], m) != DecodeStatus::kOk) continue;
          const CanFrame reply =
              encode_torque_setpoints({0.002 * m.position_icubdeg, 0, 0, 0}, {60, 60, 60, 60});
          // In the child: a refused reply shows as too few answers (exit code 2).
          if (port.send({&reply, 1}) == 1) ++answered;
        }
        if (n == 0) std::this_thread::yield();
      }
      code = answered == kFrames ? 0 : 2;
    } catch (...) {
      code = 3;
    }
    ::_exit(code);
  }
  // The host: one feedback frame per 1 ms cycle from the board; pumps in 0.1 ms steps until the
  // answer arrives (the remote runs on its own).
  std::vector<CanFrame> got(16);
  int answers = 0, in_order = 0;
  std::int64_t t_ns = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (int k = 0; k < kFrames && std::chrono::steady_clock::now() < end; ++k) {
    const CanFrame f = encode_joint_feedback(1, 0, 0, k * kIcubDegRad);
    host.pump(t_ns);
    ASSERT_EQ(board.send({&f, 1}), 1);
    for (int spin = 0; spin < 1000000; ++spin) {
      t_ns += 100000;
      host.pump(t_ns);
      const int n = board.receive(got);
      if (n == 0) {
        std::this_thread::yield();
        continue;
      }
      Message m;
      ASSERT_EQ(decode(got[0], m), DecodeStatus::kOk);
      EXPECT_EQ(m.kind, MessageKind::kTorqueSetpoints);
      in_order += m.setpoint_raw[0] == k;
      EXPECT_GE(got[0].timestamp_ns, 135000 + 135000) << "two frames' wire time at least";
      ++answers;
      break;
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the remote answered every frame";
  EXPECT_EQ(answers, kFrames);
  EXPECT_EQ(in_order, kFrames);
  EXPECT_EQ(host.bus().frames_on_wire(), 2u * kFrames);
  EXPECT_EQ(host.bus().busy_ns(), 2 * kFrames * 135000) << "wire time as on the in-process bus";
}

TEST(SharedBus, AttachErrorsNameTheSegmentAndNode) {
  try {
    SharedBusPort p("/icub-test-nothing-here", "controller");
    FAIL() << "attached to nothing";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(
        e.what(),
        "/icub-test-nothing-here: no such shared bus (start the process that owns it first)");
  }
  const std::string name = segment("names");
  SharedBusHost host(name, {}, {"controller", "logger"});
  try {
    SharedBusPort p(name, "simulator");
    FAIL() << "attached as an unknown node";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              name + ": no remote node 'simulator' (the bus offers: controller, logger)");
  }
  EXPECT_THROW(SharedBusHost("no-slash", {}, {"a"}), std::runtime_error);
}

TEST(SharedBus, FullRingsDropAndCount) {
  const std::string name = segment("full");
  SharedBusHost host(name, {}, {"remote"});
  SharedBusPort port(name, "remote");
  std::vector<CanFrame> burst(kSharedRingFrames + 10, encode_joint_feedback(2, 0, 0, 0));
  EXPECT_EQ(port.send(burst), kSharedRingFrames);
  EXPECT_EQ(port.status().tx_dropped, 10u);
  // The host side: more arrive than the remote's receive ring holds.
  VirtualBusPort board(host.bus(), "board");
  const CanFrame f = encode_joint_feedback(1, 0, 0, 0);
  for (int k = 0; k < kSharedRingFrames + 5; ++k) {
    EXPECT_EQ(board.send({&f, 1}), 1);
    host.pump(static_cast<std::int64_t>(k + 1) * 1000000);
  }
  EXPECT_EQ(port.status().rx_dropped, 5u);
  EXPECT_EQ(host.remote_rx_dropped(0), 5u);
}

TEST(SharedFrameRing, TwoThreadsLoseNothingInOrder) {
  auto ring = std::make_unique<SharedFrameRing>();
  constexpr int kN = 50000;
  std::thread producer([&] {
    for (int k = 0; k < kN;) {
      CanFrame f;
      f.id = static_cast<std::uint16_t>(k & 0x7FF);
      f.dlc = 4;
      std::memcpy(f.data.data(), &k, 4);
      if (ring->push(f)) ++k;
    }
  });
  int next = 0, bad = 0;
  while (next < kN) {
    CanFrame f;
    if (!ring->pop(f)) continue;
    int v = 0;
    std::memcpy(&v, f.data.data(), 4);
    bad += v != next;
    ++next;
  }
  producer.join();
  EXPECT_EQ(bad, 0);
}

}  // namespace
}  // namespace icub::firmware_if
