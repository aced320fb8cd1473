// hil/runtime/telemetry_ring.hpp: FIFO order and wrap-around; a full ring refuses and counts; a
// producer and a consumer thread pass 1e6 records in order with none lost when the producer
// retries, and with every refusal counted when it does not; push and pop never touch the heap.
#include "hil/runtime/telemetry_ring.hpp"

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

struct Record {
  std::uint64_t seq = 0;
  double payload[3] = {};
};

constexpr std::uint64_t kRecords = 1'000'000;

TEST(SpscRing, CapacityIsAPowerOfTwo) {
  for (std::size_t bad : {0u, 1u, 3u, 1000u}) {
    EXPECT_THROW(SpscRing<Record>{bad}, std::invalid_argument) << bad;
  }
  try {
    SpscRing<Record> r(1000);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("capacity 1000 must be a power of two"),
              std::string::npos);
  }
  EXPECT_EQ(SpscRing<Record>(2).capacity(), 2u);
  EXPECT_EQ(SpscRing<Record>(1024).capacity(), 1024u);
  EXPECT_GE(alignof(SpscRing<Record>), kCacheLine_bytes) << "indices on their own cache lines";
}

TEST(SpscRing, FifoWithWrapAroundAndCountedDrops) {
  SpscRing<Record> ring(8);
  Record r;
  EXPECT_FALSE(ring.try_pop(r)) << "empty";
  std::uint64_t next_in = 0, next_out = 0;
  for (int round = 0; round < 100; ++round) {  // wraps the 8 slots many times
    const int n = 1 + round % 8;
    for (int k = 0; k < n; ++k) ASSERT_TRUE(ring.try_push({next_in++, {1.0, 2.0, 3.0}}));
    ASSERT_EQ(ring.size(), static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      ASSERT_TRUE(ring.try_pop(r));
      ASSERT_EQ(r.seq, next_out++);
      ASSERT_EQ(r.payload[2], 3.0);
    }
    ASSERT_FALSE(ring.try_pop(r));
  }
  for (std::uint64_t k = 0; k < 8; ++k) EXPECT_TRUE(ring.try_push({1000 + k, {}}));
  EXPECT_FALSE(ring.try_push({2000, {}}));
  EXPECT_FALSE(ring.try_push({2001, {}}));
  EXPECT_EQ(ring.dropped(), 2u);
  EXPECT_EQ(ring.size(), 8u);
  ASSERT_TRUE(ring.try_pop(r));
  EXPECT_EQ(r.seq, 1000u) << "a refused push leaves the ring as it was";
  EXPECT_TRUE(ring.try_push({3000, {}}));
  EXPECT_EQ(ring.pushed(), next_in + 9);
}

// The consumer: pops until the producer is done and the ring is empty, checking the order
// (strictly increasing sequence numbers) and that no record arrives torn.
struct ConsumerResult {
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t gaps = 0;  // records missing between received ones
  std::uint64_t last_seq = 0;
  std::size_t allocations = 0;
};

void consume(SpscRing<Record>& ring, const std::atomic<bool>& producer_done,
             ConsumerResult& result) {
  const testing::AllocationGuard guard;
  Record r;
  std::uint64_t expected = 0;
  while (true) {
    // The flag first: the pushes before it are then visible to the pop that follows.
    const bool done = producer_done.load(std::memory_order_acquire);
    if (ring.try_pop(r)) {
      if (r.seq < expected || r.payload[0] != static_cast<double>(r.seq)) ++result.out_of_order;
      result.gaps += r.seq - expected;
      expected = r.seq + 1;
      result.last_seq = r.seq;
      ++result.received;
    } else if (done) {
      break;
    } else {
      std::this_thread::yield();
    }
  }
  result.allocations = guard.count();
}

TEST(SpscRing, TwoThreadsInOrderNothingLostWhenTheProducerRetries) {
  SpscRing<Record> ring(1024);
  std::atomic<bool> done{false};
  ConsumerResult consumed;
  std::uint64_t refusals = 0;
  std::size_t producer_allocations = 0;
  std::thread consumer([&] { consume(ring, done, consumed); });
  std::thread producer([&] {
    const testing::AllocationGuard guard;
    for (std::uint64_t k = 0; k < kRecords; ++k) {
      const Record r{k, {static_cast<double>(k), 0.5, -0.5}};
      while (!ring.try_push(r)) {
        ++refusals;
        std::this_thread::yield();
      }
    }
    producer_allocations = guard.count();
    done.store(true, std::memory_order_release);
  });
  producer.join();
  consumer.join();
  EXPECT_EQ(consumed.received, kRecords);
  EXPECT_EQ(consumed.out_of_order, 0u);
  EXPECT_EQ(consumed.gaps, 0u);
  EXPECT_EQ(ring.dropped(), refusals) << "every refused push is counted";
  EXPECT_EQ(ring.pushed(), kRecords);
  EXPECT_EQ(ring.size(), 0u);
  if (testing::kAllocationCountingAvailable) {
    EXPECT_EQ(producer_allocations, 0u) << "try_push allocated";
    EXPECT_EQ(consumed.allocations, 0u) << "try_pop allocated";
  }
}

TEST(SpscRing, TwoThreadsDropsAreCountedWhenTheProducerDoesNotWait) {
  // A small ring and a producer that never waits: whatever is refused is counted, and what
  // arrives is in order, so received + dropped accounts for every record.
  SpscRing<Record> ring(16);
  std::atomic<bool> done{false};
  ConsumerResult consumed;
  std::thread consumer([&] { consume(ring, done, consumed); });
  std::thread producer([&] {
    for (std::uint64_t k = 0; k < kRecords; ++k) {
      (void)ring.try_push({k, {static_cast<double>(k), 0.0, 0.0}});  // refusals: dropped(), checked
    }
    done.store(true, std::memory_order_release);
  });
  producer.join();
  consumer.join();
  EXPECT_EQ(consumed.out_of_order, 0u);
  EXPECT_EQ(consumed.received + ring.dropped(), kRecords);
  ASSERT_GT(consumed.received, 0u);
  // The drops are the gaps between received records and the records after the last one.
  EXPECT_EQ(consumed.gaps + (kRecords - 1 - consumed.last_seq), ring.dropped());
  EXPECT_EQ(ring.pushed(), consumed.received);
}

}  // namespace
}  // namespace icub::hil
