// What every benchmark binary's main() ends with: the build context (timings of an unoptimised
// build are meaningless, so the output says which it was), the common settings of the registered
// benchmarks, and Google Benchmark's run. Shared by model_bench, sim_bench, control_bench and
// ik_bench.
#pragma once

#include <vector>

#include <benchmark/benchmark.h>

namespace icub::bench {

inline void add_build_context() {
#if defined(__OPTIMIZE__) && defined(NDEBUG)
  benchmark::AddCustomContext("icub_build", "optimised");
#else
  benchmark::AddCustomContext("icub_build",
                              "NOT optimised (no -O or no NDEBUG): timings meaningless");
#endif
}

// Microseconds, and --icub_iterations' fixed count when given (> 0).
inline void apply_common(const std::vector<benchmark::internal::Benchmark*>& all,
                         long fixed_iterations) {
  for (auto* b : all) {
    b->Unit(benchmark::kMicrosecond);
    if (fixed_iterations > 0) b->Iterations(fixed_iterations);
  }
}

// Initialises Google Benchmark on the remaining arguments, runs: 0, or 2 on unknown arguments.
inline int run_benchmarks(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace icub::bench
