#include "hil/experiments/work_pool.hpp"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace icub::hil {
namespace {

// What the workers and the calling thread share, under mutex.
struct PoolState {
  explicit PoolState(std::size_t count) : n(count), ended(count) {}

  // Every item handed out has ended and no more will be.
  bool idle() const noexcept { return running == 0 && (stop || next == n); }

  const std::size_t n;
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t next = 0;            // the next item to hand out
  std::size_t running = 0;         // items under way
  std::vector<std::size_t> ended;  // the items that ended, in that order (ended_count of them)
  std::size_t ended_count = 0;
  bool stop = false;
  std::exception_ptr error;  // the first one thrown
};

void worker(PoolState& s, const std::function<void(std::size_t)>& work) {
  for (;;) {
    std::size_t i = 0;
    {
      const std::lock_guard<std::mutex> lock(s.mutex);
      if (s.stop || s.next == s.n) return;
      i = s.next++;
      ++s.running;
    }
    std::exception_ptr error;
    try {
      work(i);
    } catch (...) {
      error = std::current_exception();
    }
    {
      const std::lock_guard<std::mutex> lock(s.mutex);
      --s.running;
      if (error) {
        if (!s.error) s.error = error;
        s.stop = true;
      } else {
        s.ended[s.ended_count++] = i;
      }
    }
    s.changed.notify_all();
  }
}

// Stops the handing out and joins the threads, also when the calling thread throws.
struct Workers {
  explicit Workers(PoolState& state) : s(state) {}
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;
  ~Workers() {
    {
      const std::lock_guard<std::mutex> lock(s.mutex);
      s.stop = true;
    }
    for (std::thread& t : threads) t.join();
  }
  PoolState& s;
  std::vector<std::thread> threads;
};

// The calling thread's side: the callbacks, as items end.
void report(PoolState& s, const std::function<void(std::size_t)>& finished,
            const std::function<void(std::size_t)>& in_order) {
  std::vector<char> done(s.n, 0);
  std::size_t reported = 0, emitted = 0;
  std::unique_lock<std::mutex> lock(s.mutex);
  for (;;) {
    s.changed.wait(lock, [&] { return reported < s.ended_count || s.idle(); });
    if (reported == s.ended_count) return;
    const std::size_t upto = s.ended_count;
    lock.unlock();
    for (; reported < upto; ++reported) {
      const std::size_t i = s.ended[reported];  // written before upto was read, not since
      done[i] = 1;
      finished(i);
    }
    while (emitted < s.n && done[emitted]) in_order(emitted++);
    lock.lock();
  }
}

}  // namespace

unsigned default_jobs() noexcept { return std::max(1u, std::thread::hardware_concurrency()); }

void run_ordered(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& work,
                 const std::function<void(std::size_t)>& finished,
                 const std::function<void(std::size_t)>& in_order) {
  if (jobs <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      work(i);
      finished(i);
      in_order(i);
    }
    return;
  }
  PoolState s(n);
  {
    Workers workers(s);
    const std::size_t count = std::min<std::size_t>(jobs, n);
    workers.threads.reserve(count);
    for (std::size_t t = 0; t < count; ++t) {
      workers.threads.emplace_back([&s, &work] { worker(s, work); });
    }
    report(s, finished, in_order);
  }
  if (s.error) std::rethrow_exception(s.error);
}

}  // namespace icub::hil
