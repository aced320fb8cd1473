// firmware_if/shared_bus.hpp: a remote node in another process (fork) exchanges frames with a
// node of the host's bus, with the host's wire time and arbitration; attach errors name the
// segment and the node; full rings drop and count; the ring itself under two threads. What
// another process may write into the segment (a ring's head or tail, a frame's sequence) is a
// fault reported at once, never a long loop; a second host or a second holder of a remote node
// is refused while the first lives; what a dead one left is taken over.
#include "firmware_if/shared_bus.hpp"

#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <sys/mman.h>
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
  RingProducer writer(*ring);
  RingConsumer reader(*ring);
  constexpr int kN = 50000;
  std::thread producer([&] {
    for (int k = 0; k < kN;) {
      CanFrame f;
      f.id = static_cast<std::uint16_t>(k & 0x7FF);
      f.dlc = 4;
      std::memcpy(f.data.data(), &k, 4);
      if (writer.push(f)) ++k;
    }
  });
  int next = 0, bad = 0;
  while (next < kN && !reader.faulted()) {
    CanFrame f;
    if (!reader.pop(f)) continue;
    int v = 0;
    std::memcpy(&v, f.data.data(), 4);
    bad += v != next;
    ++next;
  }
  producer.join();
  EXPECT_EQ(bad, 0);
  EXPECT_FALSE(reader.faulted()) << describe(reader.fault());
  EXPECT_FALSE(writer.faulted()) << describe(writer.fault());
}

// The segment's file as another process of the same user maps it.
struct Outside {
  explicit Outside(const std::string& name) {
    const int fd = ::shm_open(name.c_str(), O_RDWR, 0);
    EXPECT_GE(fd, 0);
    struct stat st {};
    ::fstat(fd, &st);
    bytes = static_cast<std::size_t>(st.st_size);
    map = static_cast<char*>(::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0));
    ::close(fd);
  }
  ~Outside() { ::munmap(map, bytes); }
  void write_u64(std::size_t at, std::uint64_t v) { std::memcpy(map + at, &v, sizeof v); }
  char* map = nullptr;
  std::size_t bytes = 0;
};

TEST(SharedBus, AHeadWrittenFromOutsideIsAFaultNotAHang) {
  const std::string name = segment("head");
  SharedBusHost host(name, {}, {"controller"});
  SharedBusPort port(name, "controller");
  const CanFrame f = encode_joint_feedback(1, 0, 0, 0);
  ASSERT_EQ(port.send({&f, 1}), 1);
  host.pump(1'000'000);
  EXPECT_FALSE(host.corrupt());
  // The remote's send ring: its head 2^62 frames ahead (an 8-byte write).
  Outside outside(name);
  outside.write_u64(shared_bus_head_offset(0, true), std::uint64_t{1} << 62);
  const auto t0 = std::chrono::steady_clock::now();
  host.pump(2'000'000);
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(took_s, 0.1);
  ASSERT_TRUE(host.corrupt());
  EXPECT_NE(host.corruption().find(name + ": the ring from remote node 'controller': the other "
                                          "side's index 4611686018427387904 is not within 1024 "
                                          "frames of this side's 1"),
            std::string::npos)
      << host.corruption();
  // Declared corrupt, the bus moves nothing more across the segment.
  VirtualBusPort board(host.bus(), "board");
  ASSERT_EQ(board.send({&f, 1}), 1);
  host.pump(3'000'000);
  std::vector<CanFrame> got(4);
  EXPECT_EQ(port.receive(got), 0);
  // The producer side finds its own head overwritten.
  EXPECT_EQ(port.send({&f, 1}), 0);
  EXPECT_TRUE(port.corrupt());
  EXPECT_NE(port.corruption().find("its own index 1 was overwritten with 4611686018427387904"),
            std::string::npos)
      << port.corruption();
  EXPECT_TRUE(port.status().bus_off);
}

TEST(SharedBus, ASequenceOrAFrameNoHostWroteIsAFault) {
  const std::string name = segment("sequence");
  SharedBusHost host(name, {}, {"controller"});
  SharedBusPort port(name, "controller");
  VirtualBusPort board(host.bus(), "board");
  const CanFrame f = encode_joint_feedback(1, 0, 0, 0);
  ASSERT_EQ(board.send({&f, 1}), 1);
  host.pump(1'000'000);
  std::vector<CanFrame> got(4);
  ASSERT_EQ(port.receive(got), 1);
  // The host's ring to the remote: a head 3 frames on, slots never written.
  Outside outside(name);
  outside.write_u64(shared_bus_head_offset(0, false), 4);
  EXPECT_EQ(port.receive(got), 0);
  EXPECT_TRUE(port.corrupt());
  EXPECT_TRUE(port.status().bus_off);
  EXPECT_NE(port.corruption().find("the ring to remote node 'controller': frame 1 carries the "
                                   "sequence number 0"),
            std::string::npos)
      << port.corruption();
  // And the host notices its own head changed.
  ASSERT_EQ(board.send({&f, 1}), 1);
  host.pump(2'000'000);
  EXPECT_TRUE(host.corrupt());
  EXPECT_NE(host.corruption().find("its own index 1 was overwritten with 4"), std::string::npos)
      << host.corruption();
}

TEST(SharedBus, ASecondHolderIsRefusedWhileTheFirstLives) {
  const std::string name = segment("second");
  SharedBusHost host(name, {}, {"controller", "logger"});
  try {
    SharedBusHost again(name, {}, {"controller"});
    FAIL() << "a second host took a live bus";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), name + ": in use by its owner, pid " +
                                         std::to_string(::getpid()) +
                                         ", which is alive (another run of the same session?)");
  }
  {
    SharedBusPort first(name, "controller");
    try {
      SharedBusPort second(name, "controller");
      FAIL() << "a second process attached as the same node";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()),
                name + ": remote node 'controller' (slot 0) is in use by pid " +
                    std::to_string(::getpid()) + ", which is alive; a second one is refused");
    }
    SharedBusPort other(name, "logger");  // another slot is free
  }
  SharedBusPort after(name, "controller");  // the first one detached: free again
}

TEST(SharedBus, WhatADeadProcessHeldIsTakenOver) {
  const std::string name = segment("dead");
  // A host killed without removing its segment (no destructor runs in the child).
  const pid_t owner = ::fork();
  ASSERT_GE(owner, 0);
  if (owner == 0) {
    new SharedBusHost(name, {}, {"controller"});  // never deleted: the segment stays
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(owner, &status, 0), owner);
  try {
    SharedBusPort port(name, "controller");
    FAIL() << "attached to a dead host's bus";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), name + ": its owner, pid " + std::to_string(owner) +
                                         ", has ended (a segment left behind by an ended run) "
                                         "(start the process that owns it again)");
  }
  SharedBusHost host(name, {}, {"controller"});
  EXPECT_EQ(host.reclaimed_from(), owner);
  // A remote node killed while attached, frames queued for it: the next one takes the node over
  // and starts with the frames sent after it attached.
  VirtualBusPort board(host.bus(), "board");
  const pid_t remote = ::fork();
  ASSERT_GE(remote, 0);
  if (remote == 0) {
    new SharedBusPort(name, "controller");
    ::_exit(0);
  }
  ASSERT_EQ(::waitpid(remote, &status, 0), remote);
  const CanFrame f = encode_joint_feedback(1, 0, 0, 0);
  ASSERT_EQ(board.send({&f, 1}), 1);
  host.pump(1'000'000);
  SharedBusPort port(name, "controller");
  std::vector<CanFrame> got(4);
  EXPECT_EQ(port.receive(got), 0) << "the dead holder's frame";
  ASSERT_EQ(board.send({&f, 1}), 1);
  host.pump(2'000'000);
  EXPECT_EQ(port.receive(got), 1);
  EXPECT_FALSE(host.corrupt()) << host.corruption();
}

}  // namespace
}  // namespace icub::firmware_if
