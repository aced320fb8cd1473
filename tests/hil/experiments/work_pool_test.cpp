// The sweeps' worker pool (hil/experiments/work_pool.hpp): in_order in index order and finished
// once per item whatever the order the items end in, with one thread or several; an exception
// from an item or a callback stops the pool, joins its threads and reaches the caller.
#include "hil/experiments/work_pool.hpp"

#include <atomic>
#include <chrono>
#include <cstddef>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

// Later items end first: item i sleeps (n - i) ms.
void sleep_for_item(std::size_t i, std::size_t n) {
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(n - i)));
}

TEST(WorkPool, InOrderWhateverTheOrderTheItemsEnd) {
  constexpr std::size_t kN = 12;
  for (unsigned jobs : {1u, 2u, 3u, 16u}) {
    std::vector<int> value(kN, 0);
    std::vector<std::size_t> finished, ordered;
    run_ordered(
        kN, jobs,
        [&](std::size_t i) {
          sleep_for_item(i, kN);
          value[i] = static_cast<int>(i * i);
        },
        [&](std::size_t i) {
          EXPECT_EQ(value[i], static_cast<int>(i * i));  // work(i)'s writes are seen
          finished.push_back(i);
        },
        [&](std::size_t i) {
          for (std::size_t k = 0; k <= i; ++k) EXPECT_EQ(value[k], static_cast<int>(k * k));
          ordered.push_back(i);
        });
    ASSERT_EQ(ordered.size(), kN) << "jobs " << jobs;
    for (std::size_t i = 0; i < kN; ++i) EXPECT_EQ(ordered[i], i) << "jobs " << jobs;
    std::vector<int> seen(kN, 0);
    for (std::size_t i : finished) ++seen[i];
    for (std::size_t i = 0; i < kN; ++i) EXPECT_EQ(seen[i], 1) << "jobs " << jobs << " item " << i;
  }
}

TEST(WorkPool, RunsItemsConcurrently) {
  // Two items that each wait for the other to start: done only if they run at the same time.
  std::atomic<int> started{0};
  run_ordered(
      2, 2,
      [&](std::size_t) {
        ++started;
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (started.load() < 2 && std::chrono::steady_clock::now() < give_up) {
          std::this_thread::yield();
        }
      },
      [](std::size_t) {}, [](std::size_t) {});
  EXPECT_EQ(started.load(), 2);
}

TEST(WorkPool, NoItemsAndOneItem) {
  int calls = 0;
  run_ordered(
      0, 4, [&](std::size_t) { ++calls; }, [&](std::size_t) { ++calls; },
      [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  run_ordered(
      1, 4, [&](std::size_t) { ++calls; }, [&](std::size_t) { ++calls; },
      [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 3);
}

TEST(WorkPool, AnItemsExceptionStopsThePoolAndReachesTheCaller) {
  constexpr std::size_t kN = 40, kBad = 5;
  for (unsigned jobs : {1u, 2u, 4u}) {
    std::atomic<std::size_t> ran{0};
    std::vector<std::size_t> ordered;
    EXPECT_THROW(run_ordered(
                     kN, jobs,
                     [&](std::size_t i) {
                       ++ran;
                       std::this_thread::sleep_for(std::chrono::milliseconds(2));
                       if (i == kBad) throw std::runtime_error("item 5");
                     },
                     [](std::size_t) {}, [&](std::size_t i) { ordered.push_back(i); }),
                 std::runtime_error)
        << "jobs " << jobs;
    EXPECT_LT(ran.load(), kN) << "jobs " << jobs << ": items were handed out after the failure";
    ASSERT_LE(ordered.size(), kBad) << "jobs " << jobs;
    for (std::size_t i = 0; i < ordered.size(); ++i) EXPECT_EQ(ordered[i], i);
  }
}

TEST(WorkPool, ACallbacksExceptionJoinsTheThreads) {
  std::atomic<int> running{0};
  EXPECT_THROW(run_ordered(
                   8, 2,
                   [&](std::size_t) {
                     ++running;
                     std::this_thread::sleep_for(std::chrono::milliseconds(5));
                     --running;
                   },
                   [](std::size_t i) {
                     if (i == 0) throw std::logic_error("report");
                   },
                   [](std::size_t) {}),
               std::logic_error);
  EXPECT_EQ(running.load(), 0);  // every thread joined before the exception left the pool
}

TEST(WorkPool, DefaultJobsAtLeastOne) { EXPECT_GE(default_jobs(), 1u); }

}  // namespace
}  // namespace icub::hil
