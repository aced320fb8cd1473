// The CAN layer's costs per control cycle (firmware_if/): decoding a frame, encoding a setpoint
// frame, the host's read() of a cycle's frames from the default topology's nine buses and its
// write() of their setpoints, and the virtual boards' side, in lockstep with the virtual buses
// (tests/tools/can_rig.hpp). These belong to the tick's budget (its read and write phases).
//   can_bench [Google Benchmark flags] [--icub_iterations=N]
#include <cstdio>
#include <vector>

#include <benchmark/benchmark.h>

#include "firmware_if/protocol.hpp"
#include "tests/bench/bench_flags.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/tools/can_rig.hpp"

namespace {

using namespace icub;
using namespace icub::firmware_if;

long g_fixed_iterations = 0;

// Runs the rig's start-up; false (and the benchmark marked failed) when it does not finish.
bool started(testing::CanRig& rig, benchmark::State& state) {
  if (rig.start() > 0) return true;
  state.SkipWithError(rig.host->startup_error());
  return false;
}

void BM_Decode(benchmark::State& state) {
  const std::vector<CanFrame> frames = {encode_joint_feedback(1, 1.0, 2.0, 3.0),
                                        encode_joint_status(2, ControlMode::kTorque, 0, 0, 0),
                                        encode_ft(13, false, {1, 2, 3}, 1000.0),
                                        encode_imu_quaternion(14, {1, 0, 0, 0}),
                                        encode_torque_setpoints({1, 2, 3, 4}, {37, 37, 37, 37})};
  Message m;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode(frames[k++ % frames.size()], m));
    benchmark::DoNotOptimize(m);
  }
}

void BM_EncodeSetpoints(benchmark::State& state) {
  std::array<double, 4> tau = {1.0, -2.0, 30.0, -60.0};
  const std::array<double, 4> lim = {55.5, 37.0, 37.0, 37.0};
  for (auto _ : state) {
    tau[0] += 1e-6;
    benchmark::DoNotOptimize(encode_torque_setpoints(tau, lim));
  }
}

// One cycle of the rig with only the host's read() (or write()) timed.
void BM_HostRead(benchmark::State& state) {
  testing::CanRig rig;
  if (!started(rig, state)) return;
  for (auto _ : state) {
    state.PauseTiming();
    const double t = rig.now();
    const std::int64_t t_ns = rig.tick * 1000000;
    rig.boards->send(t, rig.readings);
    for (auto& b : rig.buses) b->advance_to(t_ns + testing::kReadAt_ns);
    state.ResumeTiming();
    rig.host->read(t, rig.state);
    state.PauseTiming();
    rig.host->write(rig.command);
    ++rig.tick;
    for (auto& b : rig.buses) b->advance_to(rig.tick * 1000000);
    rig.boards->receive(rig.now());
    state.ResumeTiming();
  }
  state.counters["frames_per_read"] = 23.0 + 4.0 + 3.0;  // feedback, F/T force + torque, IMU
}

void BM_HostWrite(benchmark::State& state) {
  testing::CanRig rig;
  if (!started(rig, state)) return;
  for (auto _ : state) {
    state.PauseTiming();
    rig.cycle(testing::CanRig::Host::kRun, false);
    rig.command.tau_Nm[0] += 1e-6;
    state.ResumeTiming();
    rig.host->write(rig.command);
  }
}

// A whole lockstep cycle: boards, nine buses, host read and write.
void BM_LockstepCycle(benchmark::State& state) {
  testing::CanRig rig;
  if (!started(rig, state)) return;
  for (auto _ : state) rig.cycle();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace icub::bench;
  if (!strip_iterations_flag(argc, argv, g_fixed_iterations)) {
    std::fputs("can_bench: --icub_iterations wants a positive integer\n", stderr);
    return 2;
  }
  std::vector<benchmark::internal::Benchmark*> all = {
      benchmark::RegisterBenchmark("BM_Decode", BM_Decode),
      benchmark::RegisterBenchmark("BM_EncodeSetpoints", BM_EncodeSetpoints),
      benchmark::RegisterBenchmark("BM_HostRead", BM_HostRead),
      benchmark::RegisterBenchmark("BM_HostWrite", BM_HostWrite),
      benchmark::RegisterBenchmark("BM_LockstepCycle", BM_LockstepCycle)};
  apply_common(all, g_fixed_iterations);
  add_build_context();
  return run_benchmarks(argc, argv);
}
