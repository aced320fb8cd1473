// hil/sil/plant_node.hpp's hanging start (the crane start-up, docs/design.md) driven over the
// default topology's in-process virtual buses by a tiny hand-written host: position mode and
// CONTROLLER_RUN on every joint board, POSITION_MOVE to the home posture; the joints reach it
// within the boards' documented accuracy (0.3 deg) while the robot hangs; the crane lowered, the
// feet land and carry the weight while position mode holds the posture (the legs' sag measured).
// Also: the standing start is unchanged by the new fields, and the hanging start's validation.
#include "hil/sil/plant_node.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/protocol.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "model/postures.hpp"

namespace icub::hil {
namespace {

using firmware_if::CanFrame;
using firmware_if::ControlMode;
using firmware_if::MotorCommand;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// The plant on the default topology's buses, and the host's port on each.
struct Rig {
  firmware_if::Topology topology = firmware_if::default_topology();
  std::vector<std::unique_ptr<firmware_if::VirtualBus>> buses;
  std::vector<std::unique_ptr<firmware_if::VirtualBusPort>> ports;
  std::vector<firmware_if::CanTransport*> host_ports, board_ports;
  std::unique_ptr<PlantNode> plant;
  model::JointVector q_reported_rad = model::JointVector::Constant(std::nan(""));

  explicit Rig(const PlantNodeConfig& config) {
    for (std::size_t b = 0; b < topology.buses.size(); ++b) {
      buses.push_back(std::make_unique<firmware_if::VirtualBus>());
      ports.push_back(std::make_unique<firmware_if::VirtualBusPort>(*buses.back(), "host"));
      host_ports.push_back(ports.back().get());
    }
    for (std::size_t b = 0; b < topology.buses.size(); ++b) {
      for (const firmware_if::BoardConfig& c : topology.buses[b].boards) {
        ports.push_back(std::make_unique<firmware_if::VirtualBusPort>(*buses[b], c.name));
        board_ports.push_back(ports.back().get());
      }
    }
    plant = std::make_unique<PlantNode>(topology, board_ports, model::icub_model(), config);
  }

  // Sends `make(address)` to every joint board on its bus.
  template <typename Make>
  void to_joint_boards(Make&& make) {
    for (int j = 0; j < model::kNumJoints; ++j) {
      const firmware_if::JointSlot& slot = topology.joints[static_cast<std::size_t>(j)];
      const std::uint8_t a = topology.buses[static_cast<std::size_t>(slot.bus)]
                                 .boards[static_cast<std::size_t>(slot.board)]
                                 .address;
      const CanFrame f = make(j, a);
      EXPECT_EQ(host_ports[static_cast<std::size_t>(slot.bus)]->send({&f, 1}), 1);
    }
  }

  // One period: the boards' frames, the host reads them 0.7 ms in (the joints' reported
  // positions) and sends what `host` sends, the plant steps.
  template <typename Host>
  void period(Host&& host) {
    const double t = plant->time_s();
    const std::int64_t t_ns = std::llround(t * 1e9);
    plant->begin_period(t);
    for (auto& b : buses) b->advance_to(t_ns + 700000);
    CanFrame rx[64];
    for (std::size_t b = 0; b < host_ports.size(); ++b) {
      for (int n = host_ports[b]->receive(rx); n > 0; n = host_ports[b]->receive(rx)) {
        for (int i = 0; i < n; ++i) {
          firmware_if::Message m;
          if (firmware_if::decode(rx[i], m) != firmware_if::DecodeStatus::kOk ||
              m.kind != firmware_if::MessageKind::kJointFeedback)
            continue;
          for (int j = 0; j < model::kNumJoints; ++j) {
            const firmware_if::JointSlot& s = topology.joints[static_cast<std::size_t>(j)];
            if (s.bus == static_cast<int>(b) &&
                topology.buses[b].boards[static_cast<std::size_t>(s.board)].address == m.source)
              q_reported_rad[j] = m.position_rad;
          }
        }
      }
    }
    host();
    const double t_next = t + plant->sim().config().period_s;
    for (auto& b : buses) b->advance_to(std::llround(t_next * 1e9));
    plant->end_period(t_next);
  }
  void period() {
    period([] {});
  }

  double error_deg(const model::JointVector& q_ref) const {
    return (plant->sim().state().q.tail<model::kNumJoints>() - q_ref).cwiseAbs().maxCoeff() *
           kRadToDeg;
  }
};

double contact_fz(const sim::Simulator& sim) {
  double fz = 0.0;
  for (const sim::ContactPoint& c : sim.state().contacts) fz += c.in_contact ? c.force_W.z() : 0.0;
  return fz;
}

TEST(PlantNode, CraneStartUpHomesInPositionModeThenLandsOnTheFeet) {
  Rig rig(hanging_plant_config());
  PlantNode& plant = *rig.plant;
  ASSERT_TRUE(plant.started_hanging());
  EXPECT_FALSE(plant.on_crane()) << "no plant-side posture hold";
  EXPECT_FALSE(plant.crane_slack());
  const sim::Simulator& sim = plant.sim();
  const double weight = -sim.model().total_mass_kg * sim.model().gravity_W.z();
  EXPECT_NEAR(plant.crane_tension_N(), weight, 0.02 * weight) << "hangs on the rope";
  const model::JointVector home = model::home_posture_rad();
  const double start_error = rig.error_deg(home);
  EXPECT_GT(start_error, 5.0) << "the start posture is off home";
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_EQ(plant.boards().joint_board(j).mode(), ControlMode::kIdle) << "power-on: idle";
  }

  // The host: position mode and run, the feedback stream, then the moves home at 0.3 rad/s.
  rig.period([&] {
    rig.to_joint_boards([](int, std::uint8_t a) {
      return firmware_if::encode_set_control_mode(a, ControlMode::kPosition);
    });
    rig.to_joint_boards([](int, std::uint8_t a) {
      return firmware_if::encode_motor_command(MotorCommand::kEnablePwmPad, a);
    });
    rig.to_joint_boards([](int, std::uint8_t a) {
      return firmware_if::encode_motor_command(MotorCommand::kControllerRun, a);
    });
  });
  rig.period([&] {
    rig.to_joint_boards([](int, std::uint8_t a) {
      return firmware_if::encode_set_broadcast_policy(a, firmware_if::kBroadcastFeedback);
    });
  });
  rig.period([&] {
    rig.to_joint_boards(
        [&](int j, std::uint8_t a) { return firmware_if::encode_position_move(a, home[j], 0.3); });
  });
  for (int j = 0; j < model::kNumJoints; ++j) {
    const hil::VirtualJointBoard& b = plant.boards().joint_board(j);
    EXPECT_EQ(b.mode(), ControlMode::kPosition) << model::kJointNames[j];
    EXPECT_TRUE(b.running()) << model::kJointNames[j];
  }
  int homing = 0;
  for (; homing < 10000 && rig.error_deg(home) > 0.3; ++homing) rig.period();
  for (int k = 0; k < 3000; ++k) rig.period();  // the integrals settle
  const double hold_error = rig.error_deg(home);
  const double reported_error = (rig.q_reported_rad - home).cwiseAbs().maxCoeff() * kRadToDeg;
  std::printf(
      "[plant-node] hanging: %.1f deg off home at the start, within 0.3 deg after %.2f s, %.3f deg "
      "after 3 s more (reported %.3f deg); rope %.1f N, hook %.3f m\n",
      start_error, homing * 1e-3, hold_error, reported_error, plant.crane_tension_N(),
      plant.crane_hook_height_m());
  EXPECT_LT(hold_error, 0.3) << "the documented hold accuracy";
  EXPECT_LT(reported_error, 0.3 + firmware_if::kIcubDegRad * kRadToDeg);
  EXPECT_LT(sim.state().v.norm(), 0.02) << "at rest";
  for (const sim::ContactPoint& c : sim.state().contacts) EXPECT_FALSE(c.in_contact);

  // The operator lowers the crane; the boards keep holding in position mode.
  const double base_z0 = sim.state().q.z();
  ASSERT_TRUE(plant.lower_crane(0.05));
  int lowering = 0;
  for (; lowering < 10000 && plant.crane_lowering(); ++lowering) rig.period();
  ASSERT_FALSE(plant.crane_lowering()) << "the hook stopped";
  for (int k = 0; k < 3000; ++k) rig.period();  // standing settles
  EXPECT_TRUE(plant.crane_slack());
  EXPECT_EQ(plant.crane_tension_N(), 0.0);
  int touching = 0;
  for (const sim::ContactPoint& c : sim.state().contacts) touching += c.in_contact ? 1 : 0;
  EXPECT_EQ(touching, sim::kNumContacts) << "on both feet, flat";
  EXPECT_NEAR(contact_fz(sim), weight, 0.01 * weight) << "the ground carries the weight";
  const model::JointVector q = sim.state().q.tail<model::kNumJoints>();
  double leg_sag = 0.0;
  for (int j = 11; j < model::kNumJoints; ++j)
    leg_sag = std::max(leg_sag, std::abs(q[j] - home[j]));
  std::printf(
      "[plant-node] lowered in %.2f s at 5 cm/s; standing in position mode: contact %.1f N of "
      "%.1f N, legs' largest error %.3f deg (knees %.3f / %.3f deg), base %.1f mm lower\n",
      lowering * 1e-3, contact_fz(sim), weight, leg_sag * kRadToDeg, (q[14] - home[14]) * kRadToDeg,
      (q[20] - home[20]) * kRadToDeg, 1e3 * (base_z0 - sim.state().q.z()));
  EXPECT_LT(leg_sag * kRadToDeg, 1.0) << "position mode holds the posture standing";
  EXPECT_LT(sim.state().v.norm(), 0.02) << "at rest";
}

TEST(PlantNode, TheStandingStartIsUnchangedByTheHangingFields) {
  PlantNodeConfig other;
  other.start_hanging.clearance_m = 0.2;  // ignored while disabled
  other.sim.crane.stiffness_Npm = 5.0;
  Rig a(PlantNodeConfig{}), b(other);
  EXPECT_TRUE(a.plant->on_crane());
  EXPECT_FALSE(a.plant->started_hanging());
  EXPECT_FALSE(a.plant->lower_crane(0.05)) << "no crane";
  for (int k = 0; k < 200; ++k) {
    a.period();
    b.period();
  }
  const auto& qa = a.plant->sim().state().q;
  const auto& qb = b.plant->sim().state().q;
  for (int i = 0; i < model::kNq; ++i) EXPECT_EQ(qa[i], qb[i]) << i;
}

TEST(PlantNode, ABadHangingStartIsRefusedByName) {
  PlantNodeConfig c = hanging_plant_config();
  c.start_hanging.clearance_m = -0.01;
  try {
    Rig rig(c);
    FAIL() << "a negative clearance accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("start_hanging.clearance_m"), std::string::npos)
        << e.what();
  }
  c = hanging_plant_config();
  c.start_hanging.initial_posture_rad[14] = 1.0;  // l_knee far beyond its upper limit
  try {
    Rig rig(c);
    FAIL() << "a posture outside the limits accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("l_knee"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace icub::hil
