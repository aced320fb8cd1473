// Counts heap allocations (malloc family and operator new) made by this thread while a guard is
// alive. Replaces the global allocation functions of the test binary, so it cannot run under
// ASan, which interposes them itself (tests skip there: see kAllocationCountingAvailable).
#pragma once

#include <cstddef>

#include <Eigen/Core>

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

// While alive, Eigen's own allocations are forbidden where Eigen can check them
// (EIGEN_RUNTIME_NO_MALLOC, the Debug builds): one asserts at its call site. Elsewhere a no-op.
class EigenMallocForbidden {
 public:
  EigenMallocForbidden() noexcept { allow(false); }
  ~EigenMallocForbidden() { allow(true); }
  EigenMallocForbidden(const EigenMallocForbidden&) = delete;
  EigenMallocForbidden& operator=(const EigenMallocForbidden&) = delete;

 private:
  static void allow(bool allowed) noexcept {
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(allowed);
#else
    (void)allowed;
#endif
  }
};

}  // namespace icub::testing
