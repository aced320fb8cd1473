// model_bench: our rigid-body algorithms timed beside MuJoCo 2.2.2 and KDL 1.5 on the same
// reduced iCub model, in the same run. See tests/bench/README.md; bench_table.py turns the JSON
// output into the comparison table of the targets (docs/design.md).
#include "tests/bench/model_bench.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <benchmark/benchmark.h>

#include "model/model.hpp"
#include "tests/bench/bench_flags.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/tools/random_state.hpp"

#ifndef ICUB_BENCH_ORACLES
#error "ICUB_BENCH_ORACLES must be 0 or 1"
#endif

namespace icub::bench {
namespace {
long g_fixed_iterations = 0;  // --icub_iterations, 0: Google Benchmark decides

// --icub_iterations=N (tests/bench/bench_flags.hpp).
bool parse_own_flags(int& argc, char** argv) {
  return strip_iterations_flag(argc, argv, g_fixed_iterations);
}
}  // namespace

benchmark::internal::Benchmark* add(const char* name, void (*fn)(benchmark::State&)) {
  benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(name, fn);
  if (g_fixed_iterations > 0) b->Iterations(g_fixed_iterations);
  return b;
}

const States& states() {
  static const States all = [] {
    testing::RandomState rng(0x1C0B'BE1Cu);
    States out{};
    for (State& s : out) {
      s.q = rng.configuration();
      s.v = rng.velocity(2.0);
      s.a = rng.velocity(5.0);
      s.tau.setZero();
      for (int j = 0; j < model::kNumJoints; ++j) s.tau[6 + j] = rng.uniform(-10.0, 10.0);
    }
    return out;
  }();
  return all;
}

}  // namespace icub::bench

int main(int argc, char** argv) {
  namespace bench = icub::bench;
  if (!icub::bench::parse_own_flags(argc, argv)) {
    std::fputs("model_bench: --icub_iterations wants a positive integer\n", stderr);
    return 1;
  }
  benchmark::SetDefaultTimeUnit(benchmark::kMicrosecond);
  (void)icub::model::icub_model();  // build the model before any timing
  (void)bench::states();
  bench::register_ours();
#if ICUB_BENCH_ORACLES
  bench::register_mujoco();
  bench::register_kdl();
  benchmark::AddCustomContext("icub_oracles", "ON");
#else
  benchmark::AddCustomContext("icub_oracles", "OFF");
#endif
  bench::add_build_context();
  benchmark::AddCustomContext("icub_nv", std::to_string(icub::model::kNv));
  benchmark::AddCustomContext("icub_states", std::to_string(bench::kNumStates));
  return bench::run_benchmarks(argc, argv);
}
