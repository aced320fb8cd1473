#include "hil/sil/plant_node.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "model/postures.hpp"
#include "sim/scenario.hpp"

namespace icub::hil {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Validates the hanging start (configure time) and enables the crane it needs.
sim::SimConfig sim_config(const PlantNodeConfig& c, const model::Model& plant) {
  sim::SimConfig s = c.sim;
  const StartHanging& h = c.start_hanging;
  if (!h.enabled) return s;
  if (!std::isfinite(h.clearance_m) || h.clearance_m < 0.0) {
    throw std::invalid_argument(
        "PlantNodeConfig.start_hanging.clearance_m: expected a height >= 0, m");
  }
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double q = h.initial_posture_rad[j];
    if (!std::isfinite(q) || q < plant.q_lower_rad[j] || q > plant.q_upper_rad[j]) {
      throw std::invalid_argument("PlantNodeConfig.start_hanging.initial_posture_rad: joint " +
                                  std::string(model::kJointNames[j]) + " outside its limits (rad)");
    }
  }
  s.crane.enabled = true;
  return s;
}

}  // namespace

model::JointVector hanging_start_posture_rad() noexcept {
  model::JointVector q = model::home_posture_rad();
  for (const int hip : {11, 17}) q[hip] += 6.0 * kDeg;    // l/r_hip_pitch
  for (const int knee : {14, 20}) q[knee] -= 6.0 * kDeg;  // l/r_knee (negative: flexed)
  return q;
}

PlantNodeConfig hanging_plant_config() {
  PlantNodeConfig c;
  c.start_hanging.enabled = true;
  c.sim.crane.enabled = true;
  return c;
}

PlantNode::PlantNode(const firmware_if::Topology& topology,
                     std::span<firmware_if::CanTransport* const> ports, const model::Model& plant,
                     const PlantNodeConfig& config)
    : plant_(plant),
      sim_(plant_, sim_config(config, plant)),
      sensors_(plant_, config.sensors),
      crane_(plant_, model::home_posture_rad()),
      boards_(topology, ports, plant_, config.boards),
      hanging_(config.start_hanging.enabled) {
  if (hanging_) {
    // Hanging at rest, the boards' torques (idle: none) from the first period.
    sim_.reset_hanging(config.start_hanging.initial_posture_rad, config.start_hanging.clearance_m);
    on_crane_ = false;
    const sim::SimState& s = sim_.state();
    tau_ = boards_.torque_command(s.q.tail<model::kNumJoints>(), s.v.tail<model::kNumJoints>());
  } else {
    // As InProcessLoop: standing at static equilibrium, one period on the crane so that the
    // sensors have contact forces to report.
    sim_.reset(sim::settled_standing_configuration(plant_, config.sim, model::home_posture_rad()),
               model::VelocityVector::Zero());
    tau_ = crane_.update(sim_.state().q, sim_.state().v);
  }
  sim_.set_torque_command(tau_);
  sim_.step();
  sensors_.sample(sim_, readings_);
}

void PlantNode::begin_period(double t_s) noexcept { boards_.send(t_s, readings_); }

void PlantNode::end_period(double t_next_s) noexcept {
  const sim::SimState& s = sim_.state();
  if (on_crane_) {
    tau_ = crane_.update(s.q, s.v);
    ++crane_cycles_;
  } else {
    tau_ = boards_.torque_command(s.q.tail<model::kNumJoints>(), s.v.tail<model::kNumJoints>());
  }
  sim_.set_torque_command(tau_);
  sim_.step();
  boards_.receive(t_next_s);
  new_setpoints_ = 0;
  for (int j = 0; j < model::kNumJoints; ++j) {
    const std::uint64_t n = boards_.joint_board(j).setpoints_received();
    new_setpoints_ += n != setpoints_[static_cast<std::size_t>(j)] ? 1 : 0;
    setpoints_[static_cast<std::size_t>(j)] = n;
  }
  if (new_setpoints_ > 0) on_crane_ = false;  // the boards hold the host's torques from now on
  sensors_.sample(sim_, readings_);
}

}  // namespace icub::hil
