// `icub-controller run`: the controller on the robot's CAN buses (docs/DEPLOYMENT.md), or on the
// buses of a SIL plant (vcan, shared memory).
//
//   configuration  the robot configuration file (--config; controller gains, start-up, runner),
//               with the command line's overrides; its rate checked against the topology's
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
#include <optional>
#include <string>

#include "hil/runtime/preflight.hpp"
#include "hil/runtime/privileges.hpp"
#include "hil/runtime/robot_config.hpp"

namespace icub::hil {

// The command line's settings over the configuration file's: each option set overrides the
// file's field (an unset option leaves it).
struct RobotOptions {
  std::string topology_path;  // empty: the built-in firmware_if/topologies/icub_1khz.yaml
  // The robot configuration file (hil/runtime/robot_config.hpp: controller, startup, runner).
  // Empty: the defaults (hil/runtime/robot.yaml's values). Its controller.period_s must match
  // the topology's control rate.
  std::string config_path;
  bool allow_root = false;
  bool skip_preflight = false;  // the interface checks (privileges are always checked)
  PreflightOptions preflight;
  std::optional<int> priority;    // runner.realtime.priority (SCHED_FIFO)
  std::optional<int> cpu;         // runner.realtime.cpu (affinity)
  bool require_realtime = false;  // true: runner.realtime.required
  bool lenient = false;           // true: runner.overrun.policy lenient (never on the robot)
  std::optional<int> max_consecutive_overruns;  // runner.overrun.max_consecutive_overruns
  std::optional<double> hard_deadline_ms;       // runner.overrun.hard_deadline_ns / 1e6
  std::optional<double> duration_s;             // runner.duration_s
  bool supported = false;  // true: runner.supported (the robot is on the crane)
  // "crane": startup.crane.enabled true; "standing": false (the boards straight to torque mode,
  // a robot already standing and supported, e.g. for bench tests of the buses).
  std::optional<std::string> startup;
  std::optional<double> gain_ramp_s;                  // controller.gain_ramp_s
  std::optional<std::string> csv_path, candump_path;  // runner.csv_path, runner.candump_path
  std::optional<int> csv_every;                       // runner.csv_every
  std::optional<double> time_scale;  // runner.time_scale (wall time per controller time)
  // A supervisor on the same host (hil/runtime/supervisor_link.hpp): its segment's name ("" none).
  // The runner then follows the supervisor's time grid, sync_offset_ms into each of its periods,
  // takes its requests and publishes the controller's status.
  std::string supervisor;
  double supervisor_wait_s = 20.0;
  double sync_offset_ms = 0.7;
  bool progress = true;
  std::function<ProcessCredentials()> credentials = current_credentials;  // tests inject them
};

// The effective configuration: the file's (or the defaults) with the options' overrides. Throws
// std::runtime_error naming the file, line and field, or the option.
RobotConfig robot_config_of(const RobotOptions& options);

[[nodiscard]] int robot_command(const RobotOptions& options, std::ostream& out, std::ostream& err);

}  // namespace icub::hil
