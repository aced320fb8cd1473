// The plant half of every SIL run over CAN (modes 1-4): the simulator, its sensor models and the
// virtual joint, F/T and IMU boards, each board on the transport it is given (a node of an
// in-process or shared virtual bus, or a SocketCAN socket on vcan), and the crane. The host half
// is hil/runtime/controller_node.hpp; hil/sil/can_loop.hpp joins the two in one process (mode 1),
// hil/sil_plant.hpp runs this in a process of its own (modes 2-4).
//
// One period from t to t + T (T the simulator's period):
//   begin_period(t)       the boards' frames of the samples taken at t (VirtualBoardSet::send)
//   ... the buses carry them, the host reads, updates and writes its setpoints ...
//   end_period(t + T)     the boards' torques (from the setpoints they held during the period)
//                         -> Simulator::step to t + T -> the boards take what arrived
//                         (VirtualBoardSet::receive(t + T), applied from t + T on) -> samples
// Two starts:
// - standing (the default): until the host's first torque setpoints have reached the boards the
//   simulator gets the gravity-compensated posture hold of sim/posture_hold.hpp (a stand-in for
//   the labs' crane and position-control phase, called "on the crane" here), not the boards'
//   torques. The constructor puts the robot standing in the home posture at static equilibrium.
// - hanging (PlantNodeConfig::start_hanging): the crane start-up (docs/design.md, start-up) with
// the
//   simulator's crane (sim/crane.hpp): the robot hangs with its soles clearance_m above the
//   ground, in initial_posture_rad, at rest; the simulator gets the boards' torques from the
//   first period (the boards start idle: limp joints, as at power-on). The host homes the joints
//   in position mode (POSITION_MOVE), then the operator lowers the crane (lower_crane) until the
//   feet carry the weight.
// Either way the constructor configures (allocates) and runs one period, sampled (time() is then
// one period). begin_period, end_period and lower_crane are noexcept and heap-free.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "firmware_if/topology.hpp"
#include "firmware_if/transport.hpp"
#include "hil/sil/virtual_boards.hpp"
#include "sim/posture_hold.hpp"
#include "sim/sensors.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulator.hpp"

namespace icub::hil {

// The home posture with the hips and knees 6 deg more flexed, so that homing visibly moves them.
model::JointVector hanging_start_posture_rad() noexcept;

struct StartHanging {
  bool enabled = false;       // off: the standing start
  double clearance_m = 0.05;  // the lowest sole corner above the ground, m (>= 0)
  model::JointVector initial_posture_rad = hanging_start_posture_rad();  // inside the limits
};

struct PlantNodeConfig {
  sim::SimConfig sim;  // start_hanging enables sim.crane (its other fields apply)
  sim::SensorConfig sensors;
  hil::VirtualBoardParams boards;
  StartHanging start_hanging;
};

// The crane start-up's plant: hanging, everything else as PlantNodeConfig{} (the boards' position
// PID is the default one, hil::kPosition*).
PlantNodeConfig hanging_plant_config();

class PlantNode {
 public:
  // ports[k]: the k-th board of the topology (hil::VirtualBoardSet's order; they must outlive
  // the node); plant: the simulated robot (copied). Throws std::invalid_argument naming the field
  // for a bad configuration.
  PlantNode(const firmware_if::Topology& topology,
            std::span<firmware_if::CanTransport* const> ports, const model::Model& plant,
            const PlantNodeConfig& config);
  PlantNode(const PlantNode&) = delete;
  PlantNode& operator=(const PlantNode&) = delete;

  void begin_period(double t_s) noexcept;
  void end_period(double t_next_s) noexcept;

  // The simulator's time, s (the start of the next period).
  double time_s() const noexcept { return sim_.state().time_s; }
  // The standing start's posture hold is on (always false when started hanging).
  bool on_crane() const noexcept { return on_crane_; }
  bool started_hanging() const noexcept { return hanging_; }
  // The crane (started hanging): the operator lowers the hook at speed_mps (> 0) until the rope is
  // slack by its margin (false: not hanging or a bad speed); the rope's state of the last sub-step.
  [[nodiscard]] bool lower_crane(double speed_mps) noexcept {
    return sim_.crane().lower(speed_mps);
  }
  bool crane_lowering() const noexcept { return sim_.crane().lowering(); }
  bool crane_slack() const noexcept { return sim_.crane().slack(); }
  double crane_tension_N() const noexcept { return sim_.crane().tension_N(); }
  double crane_hook_height_m() const noexcept { return sim_.crane().hook_height_m(); }
  std::int64_t crane_cycles() const noexcept { return crane_cycles_; }
  // Joint boards that took a new torque setpoint in the last end_period.
  int boards_with_new_setpoint() const noexcept { return new_setpoints_; }

  sim::Simulator& sim() noexcept { return sim_; }
  const sim::Simulator& sim() const noexcept { return sim_; }
  hil::VirtualBoardSet& boards() noexcept { return boards_; }
  const sim::SensorReadings& readings() const noexcept { return readings_; }
  const model::Model& model() const noexcept { return plant_; }

 private:
  model::Model plant_;
  sim::Simulator sim_;
  sim::SensorModel sensors_;
  sim::PostureHold crane_;
  hil::VirtualBoardSet boards_;
  sim::SensorReadings readings_;
  model::JointVector tau_ = model::JointVector::Zero();
  bool hanging_ = false;
  bool on_crane_ = true;
  std::int64_t crane_cycles_ = 0;
  std::array<std::uint64_t, model::kNumJoints> setpoints_{};  // per joint board
  int new_setpoints_ = 0;
};

}  // namespace icub::hil
