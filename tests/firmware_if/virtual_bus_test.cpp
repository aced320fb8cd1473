// firmware_if/virtual_bus.hpp: wire times, arbitration by identifier, per-node FIFO order,
// delivery to every other node, queue limits, bus-off, no heap; over a second of the default
// topology's traffic the busy time it measures equals the bus-load tool's budget.
#include "firmware_if/virtual_bus.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/bus_load.hpp"
#include "firmware_if/protocol.hpp"
#include "firmware_if/topology.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::firmware_if {
namespace {

CanFrame frame(std::uint16_t id, int dlc) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(dlc);
  for (int k = 0; k < dlc; ++k)
    f.data[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(id + k);
  return f;
}

std::vector<CanFrame> drain(VirtualBusPort& port) {
  std::vector<CanFrame> out(64);
  out.resize(static_cast<std::size_t>(port.receive(out)));
  return out;
}

TEST(VirtualBus, WireTimeAtTheBitrate) {
  VirtualBus bus;  // 1 Mbit/s
  VirtualBusPort a(bus, "a"), b(bus, "b");
  const CanFrame f = frame(0x130, 8);
  ASSERT_EQ(a.send({&f, 1}), 1);
  bus.advance_to(134999);
  EXPECT_TRUE(drain(b).empty()) << "8 bytes take 135 bits = 135 us";
  bus.advance_to(135000);
  const std::vector<CanFrame> got = drain(b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], f);
  EXPECT_EQ(got[0].timestamp_ns, 135000);
  EXPECT_TRUE(drain(a).empty()) << "the sender does not receive its own frame";
  EXPECT_EQ(bus.busy_ns(), 135000);

  VirtualBus slow(VirtualBusConfig{500000.0, 8, 8});
  VirtualBusPort c(slow, "c"), d(slow, "d");
  const CanFrame empty = frame(0x005, 0);
  EXPECT_EQ(c.send({&empty, 1}), 1);
  slow.advance_to(1000000);
  const std::vector<CanFrame> e = drain(d);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].timestamp_ns, 110000) << "55 bits at 500 kbit/s";
}

TEST(VirtualBus, LowestIdentifierWinsArbitration) {
  VirtualBus bus;
  VirtualBusPort host(bus, "host"), b1(bus, "board1"), b2(bus, "board2"), listener(bus, "listener");
  const CanFrame fb2 = frame(0x130, 8), fb1 = frame(0x120, 8), sp = frame(0x10F, 8);
  // Queued at the same instant in the reverse of their priority.
  EXPECT_EQ(b2.send({&fb2, 1}), 1);
  EXPECT_EQ(b1.send({&fb1, 1}), 1);
  EXPECT_EQ(host.send({&sp, 1}), 1);
  bus.advance_to(1000000);
  const std::vector<CanFrame> got = drain(listener);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x10F);
  EXPECT_EQ(got[1].id, 0x120);
  EXPECT_EQ(got[2].id, 0x130);
  EXPECT_EQ(got[0].timestamp_ns, 135000);
  EXPECT_EQ(got[1].timestamp_ns, 270000);
  EXPECT_EQ(got[2].timestamp_ns, 405000);
  EXPECT_EQ(b2.status().lost_arbitration, 2u);  // lost to 0x10F, then to 0x120
  EXPECT_EQ(b1.status().lost_arbitration, 1u);
  EXPECT_EQ(host.status().lost_arbitration, 0u);
  EXPECT_EQ(drain(host).size(), 2u);  // every other node's frames
}

TEST(VirtualBus, PerNodeFifoAndFramesQueuedWhileBusy) {
  VirtualBus bus;
  VirtualBusPort a(bus, "a"), b(bus, "b"), l(bus, "l");
  const CanFrame low = frame(0x200, 8), high = frame(0x100, 8), mid = frame(0x150, 8);
  EXPECT_EQ(a.send({&low, 1}), 1);
  EXPECT_EQ(a.send({&high, 1}), 1);  // behind 0x200 in a's queue: head-of-line
  EXPECT_EQ(b.send({&mid, 1}), 1);
  bus.advance_to(200000);  // 0x150 done at 135 us, 0x200 on the wire
  const CanFrame late = frame(0x050, 1);
  EXPECT_EQ(b.send({&late, 1}), 1);  // queued at 200 us, waits for the frame in flight
  bus.advance_to(10000000);
  const std::vector<CanFrame> got = drain(l);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].id, 0x150);
  EXPECT_EQ(got[1].id, 0x200);
  EXPECT_EQ(got[2].id, 0x050);  // beats a's 0x100 at the next arbitration
  EXPECT_EQ(got[3].id, 0x100);
  EXPECT_EQ(got[1].timestamp_ns, 270000);
  EXPECT_EQ(got[2].timestamp_ns, 270000 + bus.wire_time_ns(late));
  // An idle gap: the next frame starts when queued.
  bus.advance_to(20000000);
  EXPECT_EQ(a.send({&low, 1}), 1);
  bus.advance_to(30000000);
  EXPECT_EQ(drain(l).at(0).timestamp_ns, 20000000 + 135000);
}

TEST(VirtualBus, QueueLimitsAndBusOff) {
  VirtualBus bus(VirtualBusConfig{1e6, 2, 3});
  VirtualBusPort a(bus, "a"), b(bus, "b");
  std::vector<CanFrame> burst(5, frame(0x300, 8));
  EXPECT_EQ(a.send(burst), 2);
  EXPECT_EQ(a.status().tx_dropped, 3u);
  EXPECT_EQ(a.status().sent, 2u);
  bus.advance_to(1000000);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.send({&burst[0], 1}), 1);
    bus.advance_to(bus.now_ns() + 1000000);
  }
  EXPECT_EQ(b.status().rx_dropped, 2u) << "5 frames into a 3-frame receive queue";
  EXPECT_EQ(drain(b).size(), 3u);
  bus.set_bus_off(a.node(), true);
  EXPECT_TRUE(a.status().bus_off);
  EXPECT_EQ(a.send({&burst[0], 1}), 0);
  bus.advance_to(bus.now_ns() + 1000000);
  EXPECT_TRUE(drain(b).empty());
  bus.set_bus_off(a.node(), false);
  EXPECT_EQ(a.send({&burst[0], 1}), 1);
}

// The streams of one bus of a topology, as its boards and the host send them: every stream at
// its rate, phases spread over the cycles. Returns the frames queued per 1 ms tick.
struct Stream {
  int node;
  CanFrame frame;
  double hz;
  int phase;  // ticks
};

TEST(VirtualBus, BusyTimeEqualsTheBudgetOverASecond) {
  const Topology t = default_topology();
  const std::vector<BusLoad> loads = bus_loads(t);
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    const BusConfig& cfg = t.buses[b];
    VirtualBus bus(VirtualBusConfig{cfg.bitrate_bps, 64, 4096});
    VirtualBusPort host(bus, "host");
    std::vector<VirtualBusPort*> ports;
    std::vector<std::unique_ptr<VirtualBusPort>> owned;
    std::vector<Stream> streams;
    const bool joints = std::any_of(cfg.boards.begin(), cfg.boards.end(), [](const BoardConfig& x) {
      return x.kind == BoardKind::kJoint;
    });
    if (joints)
      streams.push_back({host.node(), encode_torque_setpoints({}, {}), t.control_rate_hz, 0});
    int k = 0;
    for (const BoardConfig& x : cfg.boards) {
      owned.push_back(std::make_unique<VirtualBusPort>(bus, x.name));
      const int node = owned.back()->node();
      const std::uint8_t a = x.address;
      switch (x.kind) {
        case BoardKind::kJoint:
          streams.push_back({node, encode_joint_feedback(a, 0, 0, 0), x.joint.feedback_hz, 0});
          streams.push_back({node, encode_joint_status(a, ControlMode::kTorque, 0, 0, 0),
                             x.joint.status_hz, 7 * k});
          // STATUS on change at its budgeted maximum (a fault flickering as fast as allowed).
          streams.push_back(
              {node, encode_joint_status(a, ControlMode::kTorque, 0, 0, kJointFaultOverCurrent),
               x.joint.status_sporadic_max_hz, 3 * k + 1});
          break;
        case BoardKind::kStrain:
          streams.push_back({node, encode_ft(a, false, {}, 1.0), x.strain.rate_hz, 0});
          streams.push_back({node, encode_ft(a, true, {}, 1.0), x.strain.rate_hz, 0});
          break;
        case BoardKind::kInertial:
          streams.push_back(
              {node, encode_imu_quaternion(a, {1, 0, 0, 0}), x.inertial.quaternion_hz, 0});
          streams.push_back({node, encode_imu_vector(a, false, {}), x.inertial.gyro_hz, 0});
          streams.push_back({node, encode_imu_vector(a, true, {}), x.inertial.accelerometer_hz, 0});
          break;
      }
      ++k;
    }
    // Polling: the host asks board 1 (or the first board) and it answers, polling_hz times.
    const std::uint8_t first = cfg.boards[0].address;
    CanFrame request = encode_set_broadcast_policy(first, 0x9);
    request.dlc = 8;  // budgeted at 8 bytes
    CanFrame reply = encode_firmware_version_reply(first, {});
    streams.push_back({host.node(), request, cfg.polling_hz, 5});
    streams.push_back({owned[0]->node(), reply, cfg.polling_hz, 6});

    const int ticks = static_cast<int>(t.control_rate_hz);  // one second
    const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / t.control_rate_hz);
    for (int tick = 0; tick < ticks; ++tick) {
      bus.advance_to(tick * period_ns);
      for (const Stream& s : streams) {
        const int every = static_cast<int>(std::lround(t.control_rate_hz / s.hz));
        if ((tick - s.phase) % every != 0 || tick < s.phase) continue;
        ASSERT_TRUE(bus.enqueue(s.node, s.frame)) << cfg.name;
      }
    }
    bus.advance_to(ticks * period_ns + 10 * period_ns);  // let the last cycle's frames finish
    const double measured = static_cast<double>(bus.busy_ns()) * 1e-9;  // s busy in 1 s
    const double budget = loads[b].load();
    EXPECT_NEAR(measured, budget, 0.01 * budget) << cfg.name << ": measured " << measured;
    EXPECT_EQ(bus.id_collisions(), 0u) << cfg.name;
  }
}

TEST(VirtualBus, NoHeapWhileRunning) {
  VirtualBus bus;
  VirtualBusPort a(bus, "a"), b(bus, "b");
  std::vector<CanFrame> out(16);
  const CanFrame f = frame(0x130, 8);
  std::size_t n = 0;
  int sent = 0;
  {
    const testing::AllocationGuard guard;
    for (int k = 0; k < 10000; ++k) {
      bus.advance_to(static_cast<std::int64_t>(k) * 1000000);
      sent += a.send({&f, 1});
      b.receive(out);
    }
    n = guard.count();
  }
  EXPECT_EQ(sent, 10000);
  EXPECT_EQ(bus.frames_on_wire(), 9999u);
  if (!testing::kAllocationCountingAvailable) {
    GTEST_SKIP() << "no malloc counting under ASan";
  }
  EXPECT_EQ(n, 0u);
}

}  // namespace
}  // namespace icub::firmware_if
