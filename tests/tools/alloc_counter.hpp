// Counts heap allocations (malloc family and operator new) made by this thread while a guard is
// alive. Replaces the global allocation functions of the test binary, so it cannot run under
// ASan, which interposes them itself (tests skip there: see kAllocationCountingAvailable).
#pragma once

#include <cstddef>

namespace icub::testing {

#if defined(ICUB_SANITIZED)
inline constexpr bool kAllocationCountingAvailable = false;
#else
inline constexpr bool kAllocationCountingAvailable = true;
#endif

class AllocationGuard {
 public:
  AllocationGuard() noexcept;
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  // Allocations by this thread since construction.
  std::size_t count() const noexcept;

 private:
  std::size_t start_;
};

// Total allocations counted on this thread so far (for a self-test of the counter).
std::size_t allocations_on_this_thread() noexcept;

}  // namespace icub::testing
