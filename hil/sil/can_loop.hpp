// SIL mode 1: the production host half (ControllerNode: RobotInterface + Controller) and the
// simulator with its virtual boards, one node per board, on the topology's buses, all in one
// process, stepped in lockstep. Deterministic: the same configuration gives the same frames, the
// same torques and the same logs, bit for bit.
//
// One period at t = k T (T the controller period):
//   sensors sampled at t  ->  boards' frames (VirtualBoardSet::send)
//   buses run to t + read_at           the feedback is on the host's queues
//   host: ControllerNode::cycle(t)     read -> update -> write (or a start-up / shut-down step)
//   buses run to t + T                 the setpoints reach the boards
//   plant: the boards' torques (from the setpoints they held at t), Simulator::step to t + T
//   boards take what arrived (VirtualBoardSet::receive(t + T)): applied from t + T on
// So a setpoint acts one period after the sensors it came from: the board applies it on arrival
// on the robot (about 0.2 ms earlier); the loop is causal and never better than the real one.
//
// Until the host's first setpoints have reached the boards the robot is held: the simulator gets
// the gravity-compensated posture hold of sim/posture_hold.hpp, not the boards' torques. With the
// crane start-up (config.node.crane.enabled) the robot hangs from the simulated crane instead,
// feet free, the boards drive it from the first period (position mode: homing, F/T
// calibration), and the loop lowers the crane, as the operator would, once the node awaits the
// ground. The plant's half (simulator, sensors, boards, crane) is hil/sil/plant_node.hpp, which the
// two-process modes run on their own.
//
// The constructor configures (allocates) and runs the start-up until the controller runs;
// step() is noexcept and heap-free.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "firmware_if/candump_log.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/sil/fault_transport.hpp"
#include "hil/sil/inprocess_loop.hpp"
#include "hil/sil/plant_node.hpp"
#include "hil/sil/virtual_boards.hpp"

namespace icub::hil {

class PeriodHook;

struct CanLoopConfig {
  InProcessLoopConfig loop;  // simulator, sensors, controller
  firmware_if::Topology topology = firmware_if::default_topology();
  hil::VirtualBoardParams boards;
  ControllerNodeConfig node;
  std::int64_t read_at_ns = 700000;  // the host's read, from the period's start
  int rx_queue_frames = 512;         // per node and bus
  int tx_queue_frames = 64;
  // The host's port on each bus wrapped in a FaultInjectingTransport (faults(bus)).
  bool fault_ports = false;
  std::uint64_t fault_seed = 1;
  // Frames kept for the candump log between flush_candump() calls (0: no log).
  std::size_t candump_capacity = 0;
  // The crane start-up (node.crane.enabled): where the robot hangs and how fast the simulated
  // operator lowers it (hil::hanging_plant_config()).
  double crane_clearance_m = 0.05;  // soles above the ground, hanging at rest
  double crane_lowering_mps = 0.05;
  // The rope is lowered until this slack: attached, but out of the way of one-foot balance and a
  // push (with the simulator's default 3 cm the harness caught the chest in the paper's push and
  // the step went inward).
  double crane_slack_margin_m = 0.3;
  double startup_timeout_s = 60.0;  // simulated; the constructor throws past it
  // Installed before the start-up (set_period_hook() replaces it later).
  PeriodHook* hook = nullptr;
  // The constructor runs the start-up until the controller runs (and throws when it fails);
  // false: step() runs it (tests of the start-up's periods).
  bool run_startup = true;
};

class CanLoop;

// Called around every period (fault scenarios, measurements); noexcept, no heap.
class PeriodHook {
 public:
  virtual ~PeriodHook() = default;
  virtual void before_period(CanLoop& loop, double t_s) noexcept = 0;  // before the boards send
  virtual void after_period(CanLoop& loop, double t_s) noexcept = 0;   // after the sensors sample
};

class CanLoop {
 public:
  // plant: the simulated robot (possibly perturbed); the controller uses icub_model(). Throws
  // std::runtime_error naming the bus, board and step when the boards' start-up fails.
  explicit CanLoop(const CanLoopConfig& config = {},
                   const model::Model& plant = model::icub_model());
  CanLoop(const CanLoop&) = delete;
  CanLoop& operator=(const CanLoop&) = delete;

  // One controller period (see above); returns the controller's command of this period.
  const control::Command& step() noexcept;

  sim::Simulator& sim() noexcept { return plant_->sim(); }
  const sim::Simulator& sim() const noexcept { return plant_->sim(); }
  control::Controller& controller() noexcept { return node_->controller(); }
  const control::Controller& controller() const noexcept { return node_->controller(); }
  ControllerNode& node() noexcept { return *node_; }
  const ControllerNode& node() const noexcept { return *node_; }
  hil::VirtualBoardSet& boards() noexcept { return plant_->boards(); }
  const sim::SensorReadings& readings() const noexcept { return plant_->readings(); }
  PlantNode& plant() noexcept { return *plant_; }
  int num_buses() const noexcept { return static_cast<int>(buses_.size()); }
  firmware_if::VirtualBus& bus(int b) noexcept { return *buses_[static_cast<std::size_t>(b)]; }
  // The host's fault decorator on bus b (config.fault_ports), else nullptr.
  hil::FaultInjectingTransport* faults(int b) noexcept {
    return faults_.empty() ? nullptr : faults_[static_cast<std::size_t>(b)].get();
  }
  // A spare node on bus b for a babbling or foreign board (attached at configure time).
  firmware_if::CanTransport& spare_port(int b) noexcept {
    return *spare_ports_[static_cast<std::size_t>(b)];
  }
  // Periods run, start-up included; cycles the robot hung on the crane.
  std::int64_t cycles() const noexcept { return cycle_; }
  // When each start-up phase ended (simulated s; -1: not run): kStartingUp, kHoming,
  // kCalibrating, kAwaitingGround, kSwitchingToTorque (indexed by NodeState).
  const std::array<double, 5>& startup_phase_end_s() const noexcept { return phase_end_s_; }
  std::int64_t crane_cycles() const noexcept { return plant_->crane_cycles(); }
  std::int64_t period_ns() const noexcept { return period_ns_; }
  std::int64_t read_at_ns() const noexcept { return read_at_ns_; }  // from the period's start

  void set_period_hook(PeriodHook* hook) noexcept { hook_ = hook; }
  // The host's node on bus b off the bus (a bus-off of its CAN controller) or back.
  void set_host_bus_off(int b, bool off) noexcept {
    bus(b).set_bus_off(ports_[static_cast<std::size_t>(b)]->node(), off);
  }
  // A controller overrun: the host misses its next n periods (no read, update or write; the
  // boards keep their last setpoints until their watchdog expires).
  void skip_host_periods(int n) noexcept { skip_host_ = n; }
  std::int64_t host_periods_skipped() const noexcept { return host_skipped_; }

  // Writes the frames logged since the last call (candump -l, virtual time from
  // firmware_if::kSilLogEpoch_s). Not for the tick: call it between periods.
  void flush_candump(std::ostream& out);
  std::uint64_t candump_overwritten() const noexcept;

 private:
  void cycle() noexcept;

  std::int64_t period_ns_;
  std::int64_t read_at_ns_;
  std::vector<std::unique_ptr<firmware_if::VirtualBus>> buses_;
  std::vector<std::unique_ptr<firmware_if::VirtualBusPort>> ports_;
  std::vector<std::unique_ptr<hil::FaultInjectingTransport>> faults_;
  std::vector<std::unique_ptr<firmware_if::VirtualBusPort>> spare_ports_;
  std::unique_ptr<firmware_if::CandumpRecorder> candump_;
  std::unique_ptr<PlantNode> plant_;
  std::unique_ptr<ControllerNode> node_;
  PeriodHook* hook_ = nullptr;
  int skip_host_ = 0;
  std::int64_t host_skipped_ = 0;
  std::int64_t cycle_ = 1;  // the period index: the simulator stepped one period before start-up
  std::array<double, 5> phase_end_s_{-1.0, -1.0, -1.0, -1.0, -1.0};
  double lowering_mps_ = 0.0;
  bool lowering_ = false;
};

}  // namespace icub::hil
