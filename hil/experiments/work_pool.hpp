// A small pool of std::threads for independent items whose results are reported in a fixed order
// (the push sweep's cells, each on its own copies of a snapshot). Configure-time code: it
// allocates and throws, nothing real-time runs through it.
#pragma once

#include <cstddef>
#include <functional>

namespace icub::hil {

// Runs work(i) for every i in [0, n) on min(jobs, n) threads; jobs <= 1 runs them in the calling
// thread, in index order, with no thread started. In the calling thread, finished(i) as each item
// ends (in the order they end), then in_order(i) for each i once items 0..i have all ended: what
// in_order writes depends neither on jobs nor on the timing. work(i) may touch only state of its
// own item (it runs alongside the other items' work and the earlier items' callbacks); the
// callbacks see everything work(i) wrote.
//
// The first exception from work or a callback stops the handing out of items: the items under
// way finish, the threads are joined, and it is rethrown. in_order is not called for the item
// that threw nor for any after it.
void run_ordered(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& work,
                 const std::function<void(std::size_t)>& finished,
                 const std::function<void(std::size_t)>& in_order);

// The default number of jobs: std::thread::hardware_concurrency(), 1 when it is unknown.
unsigned default_jobs() noexcept;

}  // namespace icub::hil
