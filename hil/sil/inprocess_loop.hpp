// The production controller closed around the simulator in one process, lockstep, no CAN: sensor
// models -> SensorState -> Controller::update -> torque commands -> Simulator::step. Used by
// `icub-sil balance` (hil/experiments/balance_command.hpp), the push sweeps (they copy it) and the
// controller's behaviour tests; hil/sil/can_loop.hpp is the same over CAN. Header only, so that any
// target linking icub_control, icub_sim and icub_sim_scenario can use it (target icub_hil_inprocess
// names those).
//
// The constructor configures (allocates); step() is noexcept and allocation-free.
#pragma once

#include "control/controller.hpp"
#include "hil/sil/sim_sensor_state.hpp"
#include "model/postures.hpp"
#include "sim/posture_hold.hpp"
#include "sim/scenario.hpp"
#include "sim/sensors.hpp"
#include "sim/simulator.hpp"

namespace icub::hil {

struct InProcessLoopConfig {
  sim::SimConfig sim;
  sim::SensorConfig sensors;
  control::ControllerConfig controller;
};

class InProcessLoop {
 public:
  // plant: the simulated robot (possibly perturbed); the controller always uses icub_model().
  explicit InProcessLoop(const InProcessLoopConfig& config = {},
                         const model::Model& plant = model::icub_model())
      : plant_(plant),
        sim_(plant_, config.sim),
        sensors_(plant_, config.sensors),
        controller_(model::icub_model(), config.controller) {
    // Standing in the home posture at static equilibrium on the contact springs (from the
    // touching pose the robot rocks onto its heels at first, which the estimator's gyro-bias
    // window would take for bias); one period under the posture hold so the sensors have
    // contact forces to report before the controller's first tick.
    sim_.reset(sim::settled_standing_configuration(plant_, config.sim, model::home_posture_rad()),
               model::VelocityVector::Zero());
    sim::PostureHold hold(plant_, model::home_posture_rad());
    sim_.set_torque_command(hold.update(sim_.state().q, sim_.state().v));
    sim_.step();
    sensors_.sample(sim_, readings_);
  }

  // One controller period: read, update, write, simulate.
  const control::Command& step() noexcept {
    return step([](control::SensorState&) {});
  }
  // The same with the SensorState edited before the controller sees it (fault injection).
  template <class Tamper>
  const control::Command& step(Tamper&& tamper) noexcept {
    to_sensor_state(readings_, sim_.state().time_s, state_);
    tamper(state_);
    const control::Command& command = controller_.update(state_);
    sim_.set_torque_command(command.tau_Nm);
    sim_.step();
    sensors_.sample(sim_, readings_);
    return command;
  }

  sim::Simulator& sim() noexcept { return sim_; }
  const sim::Simulator& sim() const noexcept { return sim_; }
  const control::Controller& controller() const noexcept { return controller_; }
  sim::SensorModel& sensors() noexcept { return sensors_; }
  const sim::SensorReadings& readings() const noexcept { return readings_; }
  control::SensorState& sensor_state() noexcept { return state_; }
  control::Controller& controller() noexcept { return controller_; }

 private:
  model::Model plant_;
  sim::Simulator sim_;
  sim::SensorModel sensors_;
  control::Controller controller_;
  sim::SensorReadings readings_;
  control::SensorState state_;
};

}  // namespace icub::hil
