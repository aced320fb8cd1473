// hil/sil/fault_transport.hpp over the virtual bus: each fault does what it says, on the
// frames it selects, deterministically for a seed; late frames are stamped when they come out;
// sets of faults act together and end alone; a babbling node starves the bus; no heap.
#include "hil/sil/fault_transport.hpp"

#include <bit>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/protocol.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

using namespace firmware_if;  // the protocol and the bus the faults act on

// A board sending one feedback frame per 1 ms cycle (the cycle number as its position) and a
// host port behind the fault injector.
struct Rig {
  VirtualBus bus;
  VirtualBusPort board{bus, "board"};
  VirtualBusPort host_port{bus, "host"};
  FaultInjectingTransport host{host_port, 7};
  std::int64_t cycle = 0;

  // One cycle: the board sends, the bus runs 1 ms, the host receives. Returns what it got.
  std::vector<CanFrame> step(std::uint16_t board_address = 1) {
    const CanFrame f = encode_joint_feedback(static_cast<std::uint8_t>(board_address), 0.0, 0.0,
                                             static_cast<double>(cycle) * kIcubDegRad);
    EXPECT_EQ(board.send({&f, 1}), 1);
    ++cycle;
    bus.advance_to(cycle * 1000000);
    std::vector<CanFrame> out(32);
    out.resize(static_cast<std::size_t>(host.receive(out)));
    return out;
  }
};

std::int32_t sequence_of(const CanFrame& f) {
  Message m;
  EXPECT_EQ(decode(f, m), DecodeStatus::kOk);
  return m.position_icubdeg;
}

TEST(FaultInjection, RandomLossAtItsRate) {
  Rig r;
  FrameFaults f;
  f.drop_probability = 0.1;
  r.host.set_receive_faults(f);
  int got = 0;
  for (int k = 0; k < 10000; ++k) got += static_cast<int>(r.step().size());
  // Binomial(10000, 0.1): 1000 +- 30; seeded, so the same count every run.
  EXPECT_NEAR(10000 - got, 1000, 120);
  EXPECT_EQ(r.host.receive_counters().dropped, static_cast<std::uint64_t>(10000 - got));
}

TEST(FaultInjection, BurstsOfCycles) {
  Rig r;
  FrameFaults f;
  f.burst_period_cycles = 100;
  f.burst_length_cycles = 5;
  r.host.set_receive_faults(f);
  std::vector<int> lost;
  for (int k = 0; k < 1000; ++k) {
    if (r.step().empty()) lost.push_back(k);
  }
  ASSERT_EQ(lost.size(), 50u);  // 5 of every 100 cycles
  // The losses come in runs of 5 consecutive cycles, 100 cycles apart.
  for (std::size_t i = 0; i + 1 < lost.size(); ++i) {
    EXPECT_EQ(lost[i + 1], lost[i] + (i % 5 != 4 ? 1 : 96)) << i;
  }
}

TEST(FaultInjection, DelayInCycles) {
  Rig r;
  FrameFaults f;
  f.delay_cycles = 3;
  r.host.set_receive_faults(f);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(r.step().empty()) << k;
  const std::int64_t wire_ns = r.bus.wire_time_ns(encode_joint_feedback(1, 0, 0, 0));
  for (int k = 3; k < 20; ++k) {
    const std::vector<CanFrame> got = r.step();
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(sequence_of(got[0]), k - 3) << "three cycles late";
    // Received when it comes out: its time on the bus (cycle k - 3) plus the 3 cycles held.
    EXPECT_EQ(got[0].timestamp_ns, k * std::int64_t{1000000} + wire_ns) << k;
    EXPECT_EQ(r.host.receive_clock_ns(), r.bus.now_ns()) << "the inner port's clock";
  }
  EXPECT_EQ(r.host.receive_counters().delayed, 20u);
}

// Two faults at once on one side, each removed alone: the other goes on.
TEST(FaultInjection, FaultSetsActTogetherAndEndAlone) {
  Rig r;
  FrameFaults late;
  late.delay_cycles = 2;
  FrameFaults other_board;  // selects board 2's frames only: the rig's board 1 passes
  other_board.silent = true;
  other_board.id_mask = 0x7F0;
  other_board.id_match = 0x120;
  FrameFaults lost;
  lost.silent = true;
  const int a = r.host.add_receive_faults(late);
  const int b = r.host.add_receive_faults(lost);
  const int c = r.host.add_receive_faults(other_board);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_GE(c, 0);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(r.step().empty()) << "lost";
  r.host.remove_receive_faults(b);
  EXPECT_TRUE(r.step().empty());
  EXPECT_TRUE(r.step().empty());
  for (int k = 0; k < 5; ++k) {
    const std::vector<CanFrame> got = r.step();
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(sequence_of(got[0]), static_cast<std::int32_t>(r.cycle - 3)) << "two cycles late";
  }
  r.host.remove_receive_faults(a);
  for (int k = 0; k < 2; ++k) {
    const std::vector<CanFrame> got = r.step();
    ASSERT_EQ(got.size(), 2u) << "a held frame keeps its delay, then this cycle's";
    EXPECT_EQ(sequence_of(got[1]), static_cast<std::int32_t>(r.cycle - 1)) << "on time again";
  }
  EXPECT_EQ(r.step().size(), 1u);
  EXPECT_TRUE(r.host.receive_faults().any()) << "the filter on board 2 still acts";
  r.host.remove_receive_faults(c);
  EXPECT_FALSE(r.host.receive_faults().any());
  // At most FaultSets::kMax at once; set_ replaces them all.
  for (int k = 0; k < FaultSets::kMax; ++k) EXPECT_GE(r.host.add_receive_faults(late), 0);
  EXPECT_EQ(r.host.add_receive_faults(late), -1);
  r.host.set_receive_faults({});
  EXPECT_FALSE(r.host.receive_faults().any());
  EXPECT_EQ(r.host.add_receive_faults(late), 1) << "slot 0 holds the set_ one";
}

TEST(FaultInjection, DuplicateCorruptAndWrongDlc) {
  Rig r;
  FrameFaults f;
  f.duplicate_probability = 1.0;
  r.host.set_receive_faults(f);
  std::vector<CanFrame> got = r.step();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], got[1]);

  f = {};
  f.corrupt_probability = 1.0;
  r.host.set_receive_faults(f);
  for (int k = 0; k < 200; ++k) {
    const CanFrame clean =
        encode_joint_feedback(1, 0.0, 0.0, static_cast<double>(r.cycle) * kIcubDegRad);
    got = r.step();
    ASSERT_EQ(got.size(), 1u);
    int bits = 0;
    for (int b = 0; b < 8; ++b)
      bits += std::popcount(static_cast<unsigned>(got[0].data[static_cast<std::size_t>(b)] ^
                                                  clean.data[static_cast<std::size_t>(b)]));
    EXPECT_EQ(bits, 1) << "one payload bit flipped";
  }
  EXPECT_EQ(r.host.receive_counters().corrupted, 200u);

  f = {};
  f.wrong_dlc_probability = 1.0;
  r.host.set_receive_faults(f);
  DecodeCounters c;
  for (int k = 0; k < 100; ++k) {
    got = r.step();
    ASSERT_EQ(got.size(), 1u);
    EXPECT_NE(got[0].dlc, 8);
    Message m;
    EXPECT_EQ(decode(got[0], m, c), DecodeStatus::kWrongDlc);
  }
  EXPECT_EQ(c.by_status[static_cast<int>(DecodeStatus::kWrongDlc)], 100u)
      << "the decoder refuses each";
}

TEST(FaultInjection, SilenceOneBoardBySendFaultsAndFilter) {
  VirtualBus bus;
  VirtualBusPort b1(bus, "b1"), b2_port(bus, "b2"), host(bus, "host");
  FaultInjectingTransport b2(b2_port, 3);
  FrameFaults silent;
  silent.silent = true;
  silent.id_mask = 0x7F0;
  silent.id_match = 0x120;  // board 2's periodic frames only
  b2.set_send_faults(silent);
  for (int k = 0; k < 10; ++k) {
    const CanFrame f1 = encode_joint_feedback(1, 0, 0, 0), f2 = encode_joint_feedback(2, 0, 0, 0),
                   poll = encode_control_mode_reply(2, ControlMode::kTorque);
    EXPECT_EQ(b1.send({&f1, 1}), 1);
    EXPECT_EQ(b2.send({&f2, 1}), 1) << "the silenced board believes it sent";
    EXPECT_EQ(b2.send({&poll, 1}), 1);  // 0x020: not selected, still sent
    bus.advance_to((k + 1) * 1000000);
  }
  std::vector<CanFrame> out(64);
  out.resize(static_cast<std::size_t>(host.receive(out)));
  int from1 = 0, from2 = 0, replies = 0;
  for (const CanFrame& f : out) {
    from1 += f.id == 0x110;
    from2 += f.id == 0x120;
    replies += f.id == 0x020;
  }
  EXPECT_EQ(from1, 10);
  EXPECT_EQ(from2, 0);
  EXPECT_EQ(replies, 10);
  EXPECT_EQ(b2.send_counters().dropped, 10u);
}

TEST(FaultInjection, BabblingNodeStarvesTheBus) {
  VirtualBus bus;
  VirtualBusPort board(bus, "board"), host(bus, "host"), bad_port(bus, "babbler");
  BabblingNode babbler(bad_port, 0x000, 16);
  int delivered = 0;
  std::vector<CanFrame> out(256);
  for (int k = 0; k < 100; ++k) {
    const CanFrame f = encode_joint_feedback(1, 0, 0, 0);
    (void)board.send({&f, 1});  // refused once its queue is full: tx_dropped, checked below
    babbler.cycle();
    bus.advance_to((k + 1) * 1000000);
    const int n = host.receive(out);
    for (int i = 0; i < n; ++i) delivered += out[static_cast<std::size_t>(i)].id == 0x110;
  }
  // 0x000 wins every arbitration and more than fills each 1 ms: the board's frames never go out.
  EXPECT_EQ(delivered, 0);
  EXPECT_GT(board.status().lost_arbitration, 90u);
  EXPECT_GT(board.status().tx_dropped, 0u) << "its queue fills up";
}

TEST(FaultInjection, SameSeedSameFaults) {
  auto run = [](std::uint64_t seed) {
    VirtualBus bus;
    VirtualBusPort a(bus, "a"), b_port(bus, "b");
    FaultInjectingTransport b(b_port, seed);
    FrameFaults f;
    f.drop_probability = 0.3;
    f.corrupt_probability = 0.2;
    b.set_receive_faults(f);
    std::vector<CanFrame> all, out(8);
    for (int k = 0; k < 500; ++k) {
      const CanFrame fr = encode_joint_feedback(1, 0, 0, k * kIcubDegRad);
      EXPECT_EQ(a.send({&fr, 1}), 1);
      bus.advance_to((k + 1) * 1000000);
      const int n = b.receive(out);
      all.insert(all.end(), out.begin(), out.begin() + n);
    }
    return all;
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(FaultInjection, NoHeapWhileInjecting) {
  Rig r;
  FrameFaults f;
  f.drop_probability = 0.1;
  f.delay_cycles = 2;
  f.duplicate_probability = 0.1;
  f.corrupt_probability = 0.1;
  r.host.set_receive_faults(f);
  r.step();  // the vectors of step() are the test's own: count the transports only
  std::vector<CanFrame> out(32);
  std::size_t n = 0;
  int sent = 0;
  {
    const testing::AllocationGuard guard;
    for (int k = 0; k < 5000; ++k) {
      const CanFrame fr = encode_joint_feedback(1, 0, 0, 0);
      sent += r.board.send({&fr, 1});
      r.bus.advance_to((k + 10) * std::int64_t{1000000});
      r.host.receive(out);
    }
    n = guard.count();
  }
  EXPECT_EQ(sent, 5000);
  if (!testing::kAllocationCountingAvailable) {
    GTEST_SKIP() << "no malloc counting under ASan";
  }
  EXPECT_EQ(n, 0u);
}

}  // namespace
}  // namespace icub::hil
