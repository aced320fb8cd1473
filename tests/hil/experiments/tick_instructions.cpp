// The instruction count of a host tick in SIL mode 1, for callgrind (tests/hil/CMakeLists.txt:
// hil.tick_instructions runs it under `valgrind --tool=callgrind --instr-atstart=no
// --toggle-collect=*ControllerNode::cycle*` and holds the count per tick under a budget).
//
//   tick_instructions [N]
//
// Sets up CanLoop as the paper's push experiment does (two feet -> one foot on the left -> 1.35 s
// -> the lateral push on the chest) with instrumentation off, runs until the step has been
// triggered and 20 swing ticks have gone by (the IK warm, the FLIP target refined), then turns
// instrumentation on for N whole CanLoop::step() periods (N = 200 by default, well inside the
// 0.55 s swing) and off again. With --toggle-collect on ControllerNode::cycle only the host
// cycle is counted: RobotInterface::read, Controller::update (estimation, the step's references
// and leg IK, the QP, the whole-body torques) and RobotInterface::write; the simulator, the
// virtual boards and the buses are not. Exit 1 (with a message) when the N ticks are not all
// swing ticks of a running node.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <valgrind/callgrind.h>

#include "hil/experiments/push_runner.hpp"

int main(int argc, char** argv) {
  using icub::control::Phase;
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  if (n <= 0 || n > 500) {
    std::fprintf(stderr, "tick_instructions: N %s: expected 1..500 (swing ticks)\n", argv[1]);
    return 2;
  }
  const icub::hil::PushExperiment e;
  auto runner = std::make_unique<icub::hil::CanPushRunner>(e);
  if (!runner->run_setup(nullptr, nullptr)) {
    std::fprintf(stderr, "tick_instructions: the set-up to one-foot balance failed\n");
    return 1;
  }
  icub::hil::CanLoop& loop = runner->loop();
  // The experiment's push (hil/experiments/push_runner.cpp's run_push), without its judgement.
  icub::sim::Push push;
  push.body = e.pushes[0].body;
  push.p_BPoint = e.pushes[0].point_m;
  push.direction_W =
      icub::model::Vec3(e.pushes[0].direction_xy[0], e.pushes[0].direction_xy[1], 0.0);
  push.duration_s = e.pushes[0].duration_s;
  push.force_N = runner->default_impulse_Ns() / e.pushes[0].duration_s;
  push.start_s = loop.sim().state().time_s;
  if (!loop.sim().add_push(push)) {
    std::fprintf(stderr, "tick_instructions: the push was refused\n");
    return 1;
  }
  int swing = 0;
  for (int k = 0; k < 2000 && swing < 20; ++k) {
    if (loop.step().phase == Phase::kStep) ++swing;
  }
  if (swing < 20) {
    std::fprintf(stderr, "tick_instructions: no step within 2 s of the push\n");
    return 1;
  }
  const double t0 = loop.sim().state().time_s;
  const std::uint64_t cycles0 = loop.node().control_cycles();
  int in_swing = 0;
  CALLGRIND_START_INSTRUMENTATION;
  for (int k = 0; k < n; ++k) {
    if (loop.step().phase == Phase::kStep) ++in_swing;
  }
  CALLGRIND_STOP_INSTRUMENTATION;
  const std::uint64_t host_cycles = loop.node().control_cycles() - cycles0;
  std::printf(
      "tick_instructions: %d host cycles (read + update + write) in the swing, t %.3f to "
      "%.3f s\n",
      n, t0, loop.sim().state().time_s);
  if (in_swing != n || host_cycles != static_cast<std::uint64_t>(n) || !loop.node().running()) {
    std::fprintf(stderr,
                 "tick_instructions: %d of %d ticks in the swing, %llu host cycles, node %s\n",
                 in_swing, n, static_cast<unsigned long long>(host_cycles),
                 icub::hil::node_state_name(loop.node().state()));
    return 1;
  }
  return 0;
}
