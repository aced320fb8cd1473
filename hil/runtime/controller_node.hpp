// The host half of every run over CAN (SIL modes 1-4 and the robot): the RobotInterface on the
// buses and the Controller, stepped once per period through ros2_control's lifecycle:
//
//   configure: ControllerNode(topology, buses, model, config)        (allocates, validates)
//   cycle(now) each period:                                           (noexcept, no heap)
//     kStartingUp  RobotInterface::startup_step until the boards run in torque mode; then
//                  Controller::activate() and the first tick in the same period
//     with the crane start-up (CraneStartupConfig::enabled; docs/design.md, start-up) the boards
//     start in position mode instead, the robot hanging on the crane with its feet free:
//     kHoming      every joint moves to the home posture (POSITION_MOVE) until all are there
//                  and still
//     kCalibrating the F/T offsets: the readings averaged over the calibrator's window, minus
//                  the wrench the model predicts for a free foot in that posture
//     kAwaitingGround  the crane lowers the robot (the operator; SIL: the plant) until the feet
//                  carry the weight (the calibrated F/T) for ground_settle_s
//     kSwitchingToTorque  Controller::activate(), its first setpoints (with the gain ramp at
//                  zero: gravity compensation) written, then SET_CONTROL_MODE torque, read back;
//                  the controller runs every period meanwhile
//     kRunning     read -> Controller::update -> write
//     kSafeStop    the controller's safe stop (its torque hold, setpoints still sent) alone for
//                  safe_stop_switch_delay_s (default 0), then also RobotInterface::shutdown_step:
//                  every joint board switched to position hold (bumpless, verified) at the
//                  controller's hold posture (Controller::hold_posture); the torque hold runs
//                  until the boards have switched, so that the hold never depends on the host
//                  afterwards (a host that stalls, a bus that goes off)
//     kStopping    the boards hold position; CONTROLLER_IDLE + PWM off once the robot is
//                  supported (set_supported). A board that did not switch (silent, faulted, its
//                  bus off) does not fail the stop: the others hold, error() names it
//     kStopped     the sequence is done; kFailed: start-up or shut-down failed (error())
//
// Every way out of kRunning goes through kSafeStop: request_stop() (SIGINT/SIGTERM, an
// overrun under the strict policy, an operator), and the controller's own safe stop (a fatal
// fault: fall, stale or invalid sensors past their allowance, the solver). The phase hooks
// (phase_clock) time read, update and write for the timing budget without a clock in control/.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "control/command.hpp"
#include "control/config_fields.hpp"
#include "control/controller.hpp"
#include "control/ft_calibration.hpp"
#include "control/sensor_state.hpp"
#include "firmware_if/robot_interface.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/transport.hpp"
#include "model/postures.hpp"

namespace icub::hil {

enum class NodeState : std::uint8_t {
  kStartingUp,
  kHoming,
  kCalibrating,
  kAwaitingGround,
  kSwitchingToTorque,
  kRunning,
  kSafeStop,
  kStopping,
  kStopped,
  kFailed
};
const char* node_state_name(NodeState s) noexcept;

// The crane start-up. Off: the boards go straight to torque mode (SIL's default: the robot
// starts standing, the plant holds it until the first setpoints).
struct CraneStartupConfig {
  bool enabled = false;
  model::JointVector home_rad = model::home_posture_rad();  // homing target, joint order
  double homing_speed_radps = 0.2;                          // POSITION_MOVE's reference speed
  double homing_tolerance_rad = 0.01;                       // every joint within this of home ...
  double still_radps = 0.05;                                // ... and slower than this ...
  double homing_settle_s = 0.3;                             // ... for this long
  double homing_timeout_s = 20.0;                           // from the start of homing
  control::FtCalibrationConfig calibration;
  // On the ground: the two feet's contact forces (calibrated reading minus the free-foot one)
  // carry this fraction of the weight, every joint slower than still_radps and the IMU's angular
  // speed below still_gyro_radps, for ground_settle_s; the crane then holds little, and the
  // robot is still (the estimator takes its gyro bias from its first 0.2 s: a robot still
  // settling from the landing would corrupt it).
  double ground_load_fraction = 0.9;
  double still_gyro_radps = 0.05;
  double ground_settle_s = 0.3;
  double ground_timeout_s = 300.0;  // the operator has this long to lower the crane
};

// Cross-field rules (ControllerNode's constructor): homing_timeout_s > homing_settle_s,
// ground_timeout_s > ground_settle_s.
template <class V>
void visit(V& v, CraneStartupConfig& c) {
  using namespace config;
  v.flag("enabled", c.enabled,
         "the crane start-up (homing, F/T calibration, lowering); false: straight to torque mode");
  v.numbers("home_rad", c.home_rad, "rad, the homing target in the model's joint order", finite());
  v.number("homing_speed_radps", c.homing_speed_radps, "rad/s, POSITION_MOVE's reference speed",
           open_closed(0.0, 2.0));
  v.number("homing_tolerance_rad", c.homing_tolerance_rad, "rad, every joint within this of home",
           positive());
  v.number("still_radps", c.still_radps, "rad/s, and slower than this", positive());
  v.number("homing_settle_s", c.homing_settle_s, "s, for this long", closed(0.0, 3600.0));
  v.number("homing_timeout_s", c.homing_timeout_s,
           "s, from the start of homing (> homing_settle_s)", open_closed(0.0, 3600.0));
  v.section("calibration", c.calibration);
  v.number("ground_load_fraction", c.ground_load_fraction,
           "the feet carry this fraction of the weight: on the ground", open_closed(0.0, 1.0));
  v.number("still_gyro_radps", c.still_gyro_radps, "rad/s, the IMU's angular speed below this",
           positive());
  v.number("ground_settle_s", c.ground_settle_s, "s, for this long", closed(0.0, 3600.0));
  v.number("ground_timeout_s", c.ground_timeout_s,
           "s, the operator has this long to lower the crane (> ground_settle_s)",
           open_closed(0.0, 3600.0));
}

struct ControllerNodeConfig {
  // With the crane start-up the node sets joint_mode position and min_protocol_minor 1.
  firmware_if::StartupConfig startup;
  CraneStartupConfig crane;
  // The controller's torque hold alone before the boards are switched to position hold (0: in
  // the period the safe stop starts: the boards' hold does not depend on the host afterwards).
  double safe_stop_switch_delay_s = 0.0;
  // POSITION_MOVE's reference speed from the angle at the switch to the hold posture.
  double safe_stop_hold_speed_radps = 0.2;
};

// The rules of every field and the ones relating them, when enabled; throws std::invalid_argument
// naming the field as the robot configuration file does ("startup.crane.homing_timeout_s").
void check_crane_startup_config(const CraneStartupConfig& c);

// The crane start-up's (above, with the home posture inside the model's joint limits) and that
// the boards end the start-up in torque mode unless the crane start-up takes them from position
// mode. Throws std::invalid_argument naming the field ("startup.interface.joint_mode").
void check_controller_node_config(const ControllerNodeConfig& c, const model::Model& model);

// The robot configuration file's startup: section (hil/runtime/robot_config.hpp).
template <class V>
void visit(V& v, ControllerNodeConfig& c) {
  using namespace config;
  v.section("interface", c.startup);
  v.section("crane", c.crane);
  v.number("safe_stop_switch_delay_s", c.safe_stop_switch_delay_s,
           "s, the controller's torque hold alone before the boards are switched to position hold",
           closed(0.0, 3600.0));
  v.number("safe_stop_hold_speed_radps", c.safe_stop_hold_speed_radps,
           "rad/s, POSITION_MOVE's reference speed to the hold posture", open_closed(0.0, 2.0));
}

// Why the node left kRunning (first cause only).
enum class StopCause : std::uint8_t { kNone, kRequested, kControllerFault, kStartupFault };
const char* stop_cause_name(StopCause c) noexcept;

// Where one cycle's time went (ns, from a caller-supplied monotonic clock; 0 without one).
struct CyclePhases {
  std::int64_t read_ns = 0, update_ns = 0, write_ns = 0;
};

class ControllerNode {
 public:
  using Clock = std::int64_t (*)() noexcept;  // monotonic ns, for CyclePhases

  // buses[i] carries topology.buses[i] (must outlive the node); model too. Throws
  // std::invalid_argument for a bad controller config or bus count.
  ControllerNode(const firmware_if::Topology& topology,
                 std::span<firmware_if::CanTransport* const> buses, const model::Model& model,
                 const control::ControllerConfig& config, const ControllerNodeConfig& node = {});

  NodeState cycle(double now_s) noexcept;

  void request_stop() noexcept { stop_requested_ = true; }
  // The robot is held (crane) or at rest on the ground: shut-down may idle the boards.
  void set_supported(bool supported) noexcept { supported_ = supported; }
  void set_phase_clock(Clock clock) noexcept { clock_ = clock; }

  NodeState state() const noexcept { return state_; }
  const ControllerNodeConfig& config() const noexcept { return config_; }
  StopCause stop_cause() const noexcept { return stop_cause_; }
  bool running() const noexcept { return state_ == NodeState::kRunning; }
  // When the node entered its current state (cycle's now), s.
  double state_since_s() const noexcept { return state_since_s_; }
  // Start-up or shut-down failure: names bus, interface, address, board and step; or the crane
  // start-up's (homing, calibration, ground, torque switch) with the joint or foot; or the
  // joint boards the shut-down gave up (interface().shutdown_unheld_joints()).
  const char* error() const noexcept {
    return error_[0] != '\0' ? error_.data() : interface_.startup_error();
  }
  // The crane start-up's calibration (its result once past kCalibrating).
  const control::FtCalibrator& calibrator() const noexcept { return calibrator_; }

  firmware_if::RobotInterface& interface() noexcept { return interface_; }
  const firmware_if::RobotInterface& interface() const noexcept { return interface_; }
  control::Controller& controller() noexcept { return controller_; }
  const control::Controller& controller() const noexcept { return controller_; }
  const control::SensorState& sensors() const noexcept { return sensors_; }
  const control::Command& command() const noexcept { return controller_.command(); }
  const CyclePhases& phases() const noexcept { return phases_; }
  // Cycles that ran the controller (kRunning and kSafeStop).
  std::uint64_t control_cycles() const noexcept { return control_cycles_; }

 private:
  void enter(NodeState s, double now_s) noexcept;
  void control_cycle(double now_s) noexcept;
  void crane_cycle(double now_s) noexcept;
  void startup_fault(double now_s, const char* what) noexcept;
  // True once `condition` has held without a break for settle_s (condition_since_s_).
  bool held(bool condition, double now_s, double settle_s) noexcept;
  // Through kSafeStop when the controller has entered its safe stop this cycle.
  void check_safe_stop(double now_s) noexcept;
  // kSafeStop's switch to position hold (after the delay); kStopping once the boards hold.
  void switch_to_hold(double now_s) noexcept;
  void shutdown(double now_s) noexcept;  // kStopping's step
  void note_unheld() noexcept;           // error_ from the interface's shut-down report
  std::int64_t now_ns() const noexcept { return clock_ != nullptr ? clock_() : 0; }

  firmware_if::RobotInterface interface_;
  control::Controller controller_;
  ControllerNodeConfig config_;
  control::SensorState sensors_;
  NodeState state_ = NodeState::kStartingUp;
  StopCause stop_cause_ = StopCause::kNone;
  double state_since_s_ = 0.0;
  bool stop_requested_ = false;
  bool supported_ = false;
  Clock clock_ = nullptr;
  CyclePhases phases_;
  std::uint64_t control_cycles_ = 0;
  control::FtCalibrator calibrator_;
  double weight_N_ = 0.0;
  double condition_since_s_ = -1.0;  // homing / ground: since when the condition holds
  std::array<char, 256> error_{};
};

}  // namespace icub::hil
