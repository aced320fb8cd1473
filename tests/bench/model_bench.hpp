// Shared pieces of model_bench: the precomputed random states every benchmark cycles over, and
// the registration functions of each side (ours, MuJoCo, KDL).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include <benchmark/benchmark.h>

#include "model/model.hpp"

namespace icub::bench {

// Power of two, so that the next index is a mask. Cycling over several states keeps the branch
// predictors and the caches from memorising a single input.
inline constexpr std::size_t kNumStates = 64;
static_assert((kNumStates & (kNumStates - 1)) == 0);

struct State {
  model::ConfigVector q;      // random base pose and joints within limits
  model::VelocityVector v;    // mixed, components in [-2, 2]
  model::VelocityVector a;    // mixed vdot, components in [-5, 5]
  model::VelocityVector tau;  // zero root wrench, joint torques in [-10, 10] N m
};
using States = std::array<State, kNumStates>;

// Seeded, built on first use (before any timing loop).
const States& states();

constexpr std::size_t next_state(std::size_t i) { return (i + 1) & (kNumStates - 1); }

// max |a - b| / max(1, max |b|), for the setup-time checks against our results.
template <class A, class B>
double rel_err(const A& a, const B& b) {
  const double scale = std::fmax(1.0, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

// Registers a benchmark (name as bench_table.py expects: keep them in sync). With
// --icub_iterations=N on the command line every benchmark runs exactly N iterations (for
// bench_table.py --callgrind, which differences instruction counts of two such runs).
benchmark::internal::Benchmark* add(const char* name, void (*fn)(benchmark::State&));

void register_ours();
void register_mujoco();  // only when built with the oracles
void register_kdl();     // only when built with the oracles

}  // namespace icub::bench
