// SIL modes 2-4: the plant (hil/sil/plant_node.hpp: simulator, sensors, virtual boards, crane, and
// the push experiment's push and judgement from the simulator's truth) and the controller
// (hil/runtime/controller_node.hpp) in two processes:
//
//   icub-sil sil [EXPERIMENT.yaml] --mode paced|vcan|lockstep   starts both, waits, prints both
//        reports and the verdict; exit 0 only if recovered. The plant is `icub-sil sil-plant`;
//        the controller is `icub-controller run` in modes 2 and 3 (with a topology and a robot
//        configuration file written for the run) and `icub-sil sil-controller` in mode 4.
//   icub-sil sil-plant [EXPERIMENT.yaml] --mode ...              the plant process alone
//   icub-sil sil-controller [EXPERIMENT.yaml] --mode lockstep    mode 4's controller alone
//
// Modes:
//   paced (2)     the nine buses are cross-process virtual buses (firmware_if/shared_bus.hpp)
//                 owned by the plant, "/<session>-<bus>"; the plant is paced on CLOCK_MONOTONIC
//                 (hil/runtime/periodic_schedule.hpp) and pumps the buses several times per
//                 period: at its start, at 0.2 ms, ahead of the host's read (bus time read_at, at
//                 wall read_at - 0.3 ms), and at T - 0.14 ms where it queues what the host wrote
//                 and runs the bus to the period's end (the setpoints' wire time), then steps.
//                 After an overrun the skipped periods are simulated at once (physics does not
//                 pause): the simulated time stays on the controller's grid. The controller runs
//                 under the real-time runner on the same grid offset by read_at (0.7 ms).
//   vcan (3)      the same, paced, on SocketCAN interfaces (vcan0..8 by default: the topology's
//                 interfaces renamed, --keep-interfaces keeps them): the host has one socket per
//                 bus, the plant one per board, filtered on the host's frames (source address 0)
//                 so that boards do not see each other's traffic; vcan has no wire time.
//   lockstep (4)  mode 3 in lockstep (hil/sil/process_link.hpp: a socketpair carries the cycle
//                 number and the cumulative frame counts; no timing dependence).
//
// In modes 2 and 3 the plant is the controller's supervisor (hil/runtime/supervisor_link.hpp,
// "/<session>-supervisor"): it publishes the time grid, requests one-foot balance at the
// experiment's one_foot_at_s and reads the controller's status after every cycle (phase, faults,
// step target, cycle count and clock), so it pushes push.after_one_foot_s after the controller
// reported one-foot balance, as in one process, and counts cycles that ended after their period.
// In mode 4 the controller asks for one-foot balance itself and the status travels with the
// handshake. The plant judges from the simulator's truth: touchdown when the right foot's
// contact force exceeds 10% of the robot's weight after the push, standing (sim/standing.hpp) at
// touchdown + settle_s (>= 3 s), recovered() as hil/experiments/recovery.hpp defines it for
// every command, the fall detector. It then requests the stop (the robot
// is at rest, supported by the ground): safe stop, position hold, idle; the plant ends when the
// controller is done.
#pragma once

#include <iosfwd>
#include <string>

namespace icub::hil {

enum class SilMode { kPaced, kVcan, kLockstep };

struct SilOptions {
  std::string experiment_path;  // "": the built-in paper experiment
  std::string topology_path;    // "": the built-in icub_1khz.yaml
  SilMode mode = SilMode::kPaced;
  std::string session = "icub-sil";  // names the shared memory: /<session>-supervisor, -<bus>
  bool keep_interfaces = false;      // vcan modes: the topology's interface names, not vcan0..8
  double read_at_ms = 0.7;           // the host's read, from the plant's period start
  double start_delay_s = 1.0;        // the plant's first period, after its configuration
  double max_duration_s = 0.0;       // > 0: instead of the experiment's max_duration_s
  std::string csv_path;              // controller: the runner's state CSV
  std::string candump_path;          // controller: the host's frames (candump -l)
  std::string plant_csv_path;        // plant: the simulator's truth
  int lockstep_fd = -1;              // lockstep: the socketpair's end (set by `sil`)
  double timeout_s = 600.0;          // `sil`: both processes are stopped after this (> 0)
  // Paced modes: wall time per simulated time (>= 1), for a host slower than real time (an
  // emulated guest); the controller's period and every logical latency stay as they are.
  double time_scale = 1.0;
  // Paced: the plant fails the run if a controller cycle ended after its period (its setpoints
  // applied a period after the feedback they used); deadline misses are reported only.
  bool strict_latency = false;
  bool progress = true;
};

// Exit status: 0 recovered (plant) / stopped cleanly (controller); 1 not recovered or the
// controller failed; 2 a configuration or start-up error (named on err). `sil` besides: 3 the
// timeout, or one process killed or failing with status 2 or more (the other then stopped);
// 128 + N stopped by signal N (SIGINT, SIGTERM, SIGHUP).
//
// `sil` supervises both processes (each in a process group of its own, sent SIGTERM should `sil`
// die): a signal, the timeout or one process's death stops them, the controller first (SIGTERM,
// its safe stop, the plant still simulating), the plant once it has ended (at the latest 2 s
// in), SIGKILL to what is left 5 s in; it reaps both and removes the session's segments that a
// killed process left (a live run's are kept). A segment set of a dead run with the same session
// is reclaimed by the plant at start-up (firmware_if/shm_segment.hpp).
[[nodiscard]] int sil_plant_command(const SilOptions& o, std::ostream& out, std::ostream& err);
[[nodiscard]] int sil_controller_command(const SilOptions& o, std::ostream& out, std::ostream& err);
[[nodiscard]] int sil_command(const SilOptions& o, std::ostream& out, std::ostream& err);

}  // namespace icub::hil
