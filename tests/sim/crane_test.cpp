// sim/crane.hpp in the simulator: hanging at rest (feet clear by the clearance, tension = the
// weight, the rope stretched by weight / k); lowering (the feet touch, the rope goes slack by its
// margin and the hook stops, the ground then carries the weight); deterministic lowering; off by
// default (a default run and one with the crane explicitly off and other crane parameters give
// the same bits); the configuration's validation. The joints are held by a plain PD here (the
// boards' position loop without its integral).
#include "sim/crane.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "sim/simulator.hpp"

namespace icub::sim {
namespace {

constexpr double kClearance = 0.05;

SimConfig crane_config() {
  SimConfig c;
  c.crane.enabled = true;
  return c;
}

// A joint PD on the home posture (the boards' position loop without the integral).
void hold(Simulator& sim, const model::JointVector& q_ref) {
  const SimState& s = sim.state();
  sim.set_torque_command(200.0 * (q_ref - s.q.tail<model::kNumJoints>()) -
                         5.0 * s.v.tail<model::kNumJoints>());
}

// The lowest sole corner's height, m.
double lowest_corner_z(const Simulator& sim) {
  model::Data d;
  model::forward_kinematics(sim.model(), d, sim.state().q);
  double z = 1e9;
  for (int k = 0; k < kNumContacts; ++k) {
    const model::Frame sole = model::sole_frame(static_cast<model::Foot>(k / 4));
    z = std::min(z, model::frame_pose(d, sole).act(Simulator::contact_corner(k)).z());
  }
  return z;
}

double contact_fz(const Simulator& sim) {
  double fz = 0.0;
  for (const ContactPoint& c : sim.state().contacts) fz += c.in_contact ? c.force_W.z() : 0.0;
  return fz;
}

double weight_N(const Simulator& sim) {
  return -sim.model().total_mass_kg * sim.model().gravity_W.z();
}

std::unique_ptr<Simulator> hanging(const SimConfig& config = crane_config()) {
  auto sim = std::make_unique<Simulator>(model::icub_model(), config);
  sim->reset_hanging(model::home_posture_rad(), kClearance);
  return sim;
}

TEST(Crane, HangsAtRestWithTheFeetClearAndTheWeightOnTheRope) {
  auto sim = hanging();
  ASSERT_TRUE(sim->crane().attached());
  EXPECT_NEAR(lowest_corner_z(*sim), kClearance, 1e-9) << "placed at the clearance";
  const model::JointVector home = model::home_posture_rad();
  for (int k = 0; k < 3000; ++k) {
    hold(*sim, home);
    sim->step();
  }
  const SimState& s = sim->state();
  EXPECT_LT(s.v.head<6>().norm(), 1e-3) << "at rest: the harness damped the swing";
  const double w = weight_N(*sim);
  const Crane& crane = sim->crane();
  std::printf(
      "[crane] hanging: tension %.2f N (weight %.2f N), stretch %.2f cm, feet %.2f cm "
      "above the ground\n",
      crane.tension_N(), w, 100.0 * crane.stretch_m(), 100.0 * lowest_corner_z(*sim));
  EXPECT_NEAR(crane.tension_N(), w, 0.005 * w);
  EXPECT_NEAR(crane.stretch_m(), w / crane.config().stiffness_Npm, 1e-3);
  EXPECT_NEAR(s.crane_force_W.z(), w, 0.005 * w);
  EXPECT_FALSE(crane.slack());
  // The PD's sag of the legs lowers the feet by a few millimetres at most.
  EXPECT_NEAR(lowest_corner_z(*sim), kClearance, 0.01);
  for (const ContactPoint& c : s.contacts) EXPECT_FALSE(c.in_contact);
}

// Lowers at speed until the hook stops; returns the periods it took.
int lower_until_stopped(Simulator& sim, double speed_mps, int max_periods) {
  const model::JointVector home = model::home_posture_rad();
  EXPECT_TRUE(sim.crane().lower(speed_mps));
  int k = 0;
  for (; k < max_periods && sim.crane().lowering(); ++k) {
    hold(sim, home);
    sim.step();
  }
  return k;
}

TEST(Crane, LoweredTheFeetLandAndTheGroundCarriesTheWeight) {
  auto sim = hanging();
  const model::JointVector home = model::home_posture_rad();
  for (int k = 0; k < 1000; ++k) {
    hold(*sim, home);
    sim->step();
  }
  const double hook0 = sim->crane().hook_height_m();
  const double stretch0 = sim->crane().stretch_m();
  const double speed = 0.05;
  const int periods = lower_until_stopped(*sim, speed, 10000);
  ASSERT_FALSE(sim->crane().lowering()) << "the hook stops";
  const double lowered = hook0 - sim->crane().hook_height_m();
  std::printf("[crane] lowered %.2f cm in %.2f s at %.0f cm/s\n", 100.0 * lowered,
              periods * sim->config().period_s, 100.0 * speed);
  // Down by the clearance, the stretch and the slack margin (the contact's compression aside).
  EXPECT_NEAR(lowered, kClearance + stretch0 + sim->crane().config().slack_margin_m, 0.01);
  EXPECT_NEAR(lowered, speed * periods * sim->config().period_s, speed * 1e-3);
  for (int k = 0; k < 1000; ++k) {
    hold(*sim, home);
    sim->step();
  }
  EXPECT_TRUE(sim->crane().slack());
  EXPECT_EQ(sim->crane().tension_N(), 0.0);
  EXPECT_EQ(sim->state().crane_force_W, model::Vec3::Zero());
  const double w = weight_N(*sim);
  std::printf("[crane] standing: contact forces %.2f N (weight %.2f N)\n", contact_fz(*sim), w);
  EXPECT_NEAR(contact_fz(*sim), w, 0.01 * w);
  int touching = 0;
  for (const ContactPoint& c : sim->state().contacts) touching += c.in_contact ? 1 : 0;
  EXPECT_EQ(touching, kNumContacts) << "both feet flat";
}

TEST(Crane, LoweringIsDeterministic) {
  auto run = [] {
    auto sim = hanging();
    lower_until_stopped(*sim, 0.08, 5000);
    return sim;
  };
  const auto a = run(), b = run();
  EXPECT_EQ(std::memcmp(a->state().q.data(), b->state().q.data(), sizeof(double) * model::kNq), 0);
  EXPECT_EQ(a->crane().hook_height_m(), b->crane().hook_height_m());
  EXPECT_EQ(a->state().time_s, b->state().time_s);
}

TEST(Crane, OffByDefaultChangesNoBits) {
  SimConfig off;
  off.crane.enabled = false;  // explicitly, with other crane parameters
  off.crane.stiffness_Npm = 123.0;
  off.crane.rest_length_m = 2.0;
  Simulator a(model::icub_model(), SimConfig{}), b(model::icub_model(), off);
  const model::JointVector home = model::home_posture_rad();
  Push push;
  push.force_N = 40.0;
  push.start_s = 0.05;
  push.duration_s = 0.05;
  for (Simulator* s : {&a, &b}) {
    s->reset_standing(home);
    EXPECT_TRUE(s->add_push(push));
    EXPECT_FALSE(s->crane().attached());
  }
  for (int k = 0; k < 300; ++k) {
    hold(a, home);
    hold(b, home);
    a.step();
    b.step();
  }
  EXPECT_EQ(std::memcmp(a.state().q.data(), b.state().q.data(), sizeof(double) * model::kNq), 0);
  EXPECT_EQ(std::memcmp(a.state().v.data(), b.state().v.data(), sizeof(double) * model::kNv), 0);
  EXPECT_EQ(a.state().crane_force_W, model::Vec3::Zero());
  // reset_hanging with the crane off only raises the robot: it falls.
  b.reset_hanging(home, kClearance);
  EXPECT_FALSE(b.crane().attached());
  EXPECT_FALSE(b.crane().lower(0.05));
  for (int k = 0; k < 50; ++k) b.step();
  EXPECT_LT(b.state().v[2], -0.2) << "falling";
}

TEST(Crane, LowerRefusesABadSpeed) {
  auto sim = hanging();
  EXPECT_FALSE(sim->crane().lower(0.0));
  EXPECT_FALSE(sim->crane().lower(-0.1));
  EXPECT_FALSE(sim->crane().lower(std::nan("")));
  EXPECT_FALSE(sim->crane().lowering());
  EXPECT_TRUE(sim->crane().lower(0.01));
  sim->crane().stop();
  EXPECT_FALSE(sim->crane().lowering());
}

TEST(Crane, ABadConfigurationIsRefusedByName) {
  SimConfig c = crane_config();
  c.crane.stiffness_Npm = 0.0;
  try {
    Simulator sim(model::icub_model(), c);
    FAIL() << "accepted a zero stiffness";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CraneConfig.stiffness_Npm"), std::string::npos)
        << e.what();
  }
  c = crane_config();
  c.crane.slack_margin_m = -1.0;
  EXPECT_THROW(Simulator(model::icub_model(), c), std::invalid_argument);
  c.crane.enabled = false;  // not validated when off
  EXPECT_NO_THROW(Simulator(model::icub_model(), c));
}

}  // namespace
}  // namespace icub::sim
