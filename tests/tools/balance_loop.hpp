// The production controller closed around the simulator in one process, lockstep, no CAN: sensor
// models -> SensorState -> Controller::update -> torque commands -> Simulator::step. For the
// controller's behaviour tests ([M3]); the SIL over CAN comes with hil/.
#pragma once

#include <memory>

#include "control/controller.hpp"
#include "model/postures.hpp"
#include "sim/posture_hold.hpp"
#include "sim/scenario.hpp"
#include "sim/sensors.hpp"
#include "sim/simulator.hpp"
#include "tests/tools/sim_sensor_state.hpp"

namespace icub::testing {

struct BalanceLoopConfig {
  sim::SimConfig sim;
  sim::SensorConfig sensors;
  control::ControllerConfig controller;
};

class BalanceLoop {
 public:
  // plant: the simulated robot (possibly perturbed); the controller always uses icub_model().
  explicit BalanceLoop(const BalanceLoopConfig& config = {},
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

}  // namespace icub::testing
