// `icub-controller run`: the controller on the robot's CAN buses (docs/DEPLOYMENT.md), or on the
// buses of a SIL plant (vcan, shared memory).
//
//   configure   the topology file (validated: errors name file, line, field), the privileges
//               (root refused without --allow-root; CAP_SYS_NICE / CAP_IPC_LOCK or the limits),
//               the pre-flight checks of every interface (up, CAN, bitrate, txqueuelen; an error
//               stops here), one SocketCAN socket per bus
//   activate    the real-time runner (hil/runtime/realtime_runner.hpp): logger thread, mlockall,
//               stack prefault, SCHED_FIFO, affinity; the strict overrun policy by default
//   run         the boards' start-up (firmware versions, broadcast policies, the mode read
//               back, every stream seen); with --startup crane (the default) the crane start-up
//               (docs/design.md, start-up; hil/runtime/controller_node.hpp): homing in position
//               mode, F/T calibration with the feet free, waiting for the operator to lower the
//               robot, torque mode from gravity compensation, the gain ramp; then read -> update ->
//               write each 1 ms period
//   deactivate  SIGINT/SIGTERM, --duration, a strict overrun or a controller fault: damping, then
//               position hold on every joint board; idle only with --supported (the robot on
//               the crane); otherwise the boards are left holding position and the command
//               returns after the runner's exit_holding_after_s
//
// Frames from addresses the topology does not have on a bus are counted per bus and reported at
// the end, as are the decoder's rejections. Exit status: 0 after a clean stop, 1 when a check,
// the start-up or the shut-down failed, 2 for bad options or files.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "hil/runtime/preflight.hpp"
#include "hil/runtime/privileges.hpp"

namespace icub::hil {

struct RobotOptions {
  std::string topology_path;  // empty: the built-in firmware_if/topologies/icub_1khz.yaml
  bool allow_root = false;
  bool skip_preflight = false;  // the interface checks (privileges are always checked)
  PreflightOptions preflight;
  int priority = 80;              // SCHED_FIFO
  int cpu = -1;                   // affinity
  bool require_realtime = false;  // refuse to run without SCHED_FIFO and mlockall
  bool lenient = false;           // the lenient overrun policy (never on the robot)
  int max_consecutive_overruns = 2;
  double hard_deadline_ms = 0.9;  // strict: a period's work past this is a fault
  double duration_s = 0.0;        // > 0: safe stop after this long
  bool supported = false;         // the robot is on the crane: the shut-down idles the boards
  // "crane" (default): the crane start-up; "standing": the boards straight to torque mode (a
  // robot already standing and supported, e.g. for bench tests of the buses).
  std::string startup = "crane";
  double gain_ramp_s = 2.0;  // the crane start-up's gain ramp (unless the controller file has one)
  std::string csv_path, candump_path;
  int csv_every = 10;
  // A supervisor on the same host (hil/runtime/supervisor_link.hpp): its segment's name ("" none).
  // The runner then follows the supervisor's time grid, sync_offset_ms into each of its periods,
  // takes its requests and publishes the controller's status.
  std::string supervisor;
  double supervisor_wait_s = 20.0;
  double sync_offset_ms = 0.7;
  double time_scale = 1.0;  // wall time per controller time (RunnerConfig::time_scale)
  bool progress = true;
  std::function<ProcessCredentials()> credentials = current_credentials;  // tests inject them
};

int robot_command(const RobotOptions& options, std::ostream& out, std::ostream& err);

}  // namespace icub::hil
