// Real-time rule: no algorithm touches the heap (docs/design.md, real-time rules). The counter
// replaces the allocation functions, so this runs in the non-sanitised builds only; debug builds
// also define EIGEN_RUNTIME_NO_MALLOC and forbid Eigen allocations outright.
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "model/aba.hpp"
#include "model/centroidal.hpp"
#include "model/crba.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"
#include "tests/tools/alloc_counter.hpp"
#include "tests/tools/random_state.hpp"

namespace icub::model {
namespace {

TEST(AllocationGuard, CountsHeapAllocations) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "sanitised build: ASan owns malloc";
  testing::AllocationGuard guard;
  auto p = std::make_unique<int>(3);
  void* volatile raw = std::malloc(16);  // volatile: the compiler may not elide the pair
  std::free(raw);
  std::vector<double> grown(100);
  EXPECT_EQ(guard.count(), 3u);
  EXPECT_EQ(grown.size(), 100u);
  EXPECT_EQ(*p, 3);
}

TEST(Allocation, NoAlgorithmAllocates) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "sanitised build: ASan owns malloc";
  const Model& m = icub_model();
  auto d = std::make_unique<Data>();  // the one allocation, at configure time
  testing::RandomState rs(11);
  // Inputs drawn before the guard: the generator itself may allocate.
  constexpr int kTicks = 2000;
  std::vector<ConfigVector> qs(16);
  std::vector<VelocityVector> vs(16);
  for (auto& q : qs) q = rs.configuration();
  for (auto& v : vs) v = rs.velocity(2.0);
  FrameJacobian J;
  double sink = 0.0;

  const testing::EigenMallocForbidden no_eigen_malloc;
  testing::AllocationGuard guard;
  for (int t = 0; t < kTicks; ++t) {
    const ConfigVector& q = qs[t % 16];
    const VelocityVector& v = vs[t % 16];
    forward_kinematics(m, *d, q, v);
    frame_jacobian(m, *d, Frame::kLeftSole, J);
    sink += frame_jdot_v(m, *d, Frame::kRightSole)[0];
    center_of_mass(m, *d);
    centroidal_map(m, *d);
    centroidal_bias(m, *d);
    sink += crba(m, *d, q)(0, 0);
    sink += rnea(m, *d, q, v, v)[0];
    sink += nonlinear_effects(m, *d, q, v)[0];
    sink += aba(m, *d, q, v, v)[0];
  }
  const std::size_t allocations = guard.count();
  EXPECT_EQ(allocations, 0u) << "heap allocations in " << kTicks << " ticks of every algorithm";
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace icub::model
