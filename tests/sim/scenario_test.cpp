// Scenario files (sim/scenario.hpp): the shipped examples load, defaults are the embedded ones,
// and every kind of bad input stops with a message naming the file, the field and what was
// expected. Also the pieces a scenario configures: the model mismatch (sim/model_mismatch.hpp),
// the settled standing placement and the fall detector (sim/fall_detector.hpp).
#include "sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "sim/fall_detector.hpp"
#include "sim/model_mismatch.hpp"
#include "sim/scenario_dump.hpp"

namespace icub::sim {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> example_scenarios() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(ICUB_SCENARIO_DIR)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Writes text to a fresh file in the temporary directory and returns its path.
std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() /
                     ("icub_scenario_test_" + std::to_string(::getpid()) + "_" + name + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

// The message load_scenario() throws for this text (fails the test if it does not throw).
std::string load_error(const std::string& name, const std::string& text,
                       std::string* path = nullptr) {
  const std::string file = write_temp(name, text);
  if (path != nullptr) *path = file;
  try {
    load_scenario(file);
  } catch (const std::runtime_error& e) {
    fs::remove(file);
    return e.what();
  }
  fs::remove(file);
  ADD_FAILURE() << name << ": no error for\n" << text;
  return "";
}

// Asserts that the message names the file, the field and contains each of the expected parts.
void expect_message(const std::string& name, const std::string& text, const std::string& field,
                    std::initializer_list<const char*> parts) {
  std::string file;
  const std::string msg = load_error(name, text, &file);
  SCOPED_TRACE(name + ": " + msg);
  EXPECT_EQ(msg.rfind(file, 0), 0u) << "the message starts with the file";
  EXPECT_NE(msg.find(": " + field + ": "), std::string::npos) << "names the field " << field;
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "contains '" << p << "'";
  std::printf("  %-22s %s\n", name.c_str(), msg.substr(file.size()).c_str());
}

TEST(Scenario, EveryExampleLoads) {
  const std::vector<fs::path> files = example_scenarios();
  ASSERT_GE(files.size(), 3u) << ICUB_SCENARIO_DIR;
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const Scenario s = load_scenario(f.string());
    EXPECT_EQ(s.source, f.string());
    EXPECT_GT(s.duration_s, 0.0);
    EXPECT_FALSE(s.description.empty()) << "each example says what it is";
    // Each example is a data file with a header comment.
    std::ifstream in(f);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first.rfind("#", 0), 0u) << "header comment";
  }
}

TEST(Scenario, ExamplesHoldWhatTheySay) {
  const std::string dir = ICUB_SCENARIO_DIR;
  const Scenario standing = load_scenario(dir + "/standing.yaml");
  EXPECT_DOUBLE_EQ(standing.duration_s, 10.0);
  EXPECT_TRUE(standing.initial.standing);
  EXPECT_TRUE(standing.initial.settled);
  EXPECT_EQ(standing.hold.gravity_compensation, GravityCompensation::kLive);
  EXPECT_TRUE(standing.pushes.empty());

  const Scenario drop = load_scenario(dir + "/drop_5cm.yaml");
  EXPECT_DOUBLE_EQ(drop.initial.drop_height_m, 0.05);
  EXPECT_FALSE(drop.initial.settled) << "a drop starts in the air";
  EXPECT_EQ(drop.hold.gravity_compensation, GravityCompensation::kFrozen);

  const Scenario push = load_scenario(dir + "/push_lateral.yaml");
  ASSERT_EQ(push.pushes.size(), 1u);
  const Push& p = push.pushes[0].push;
  EXPECT_EQ(p.body, model::icub_model().frame_body[model::index(model::Frame::kChest)]);
  EXPECT_DOUBLE_EQ(p.impulse_Ns(), 4.0);
  EXPECT_DOUBLE_EQ(p.force_N, 40.0);
  EXPECT_EQ(p.direction_W, model::Vec3::UnitY());
  EXPECT_EQ(push.sensors.seed, 42u);
}

TEST(Scenario, AbsentSectionsGiveTheEmbeddedDefaults) {
  const Scenario s = parse_scenario("description: the defaults\n", "defaults.yaml");
  const SimConfig d;
  EXPECT_EQ(s.sim.period_s, d.period_s);
  EXPECT_EQ(s.sim.substeps, d.substeps);
  EXPECT_EQ(s.sim.contact.normal_stiffness_Npm, d.contact.normal_stiffness_Npm);
  EXPECT_EQ(s.sim.contact.friction_coefficient, d.contact.friction_coefficient);
  EXPECT_EQ(s.sim.joints.actuator_time_constant_s, d.joints.actuator_time_constant_s);
  EXPECT_EQ(s.initial.q_joints_rad, home_posture_rad());
  EXPECT_TRUE(s.initial.standing);
  EXPECT_EQ(s.hold.gains.kp_Nmprad, PostureHoldGains{}.kp_Nmprad);
  EXPECT_EQ(s.hold.gains.kd_Nmsprad, PostureHoldGains{}.kd_Nmsprad);
  EXPECT_EQ(s.sensors.seed, SensorConfig{}.seed);
  EXPECT_TRUE(s.mismatch.is_identity());
  EXPECT_TRUE(s.pushes.empty());
}

TEST(Scenario, ReadsEverySection) {
  const Scenario s = parse_scenario(R"(
duration_s: 2.5
sim: {period_s: 0.002, substeps: 8, gravity: false, contact_enabled: true,
      contact: {normal_stiffness_Npm: 2.0e5, friction_coefficient: 0.6},
      joints: {damping_from_urdf: false, damping_Nmsprad: 0.5, actuator_time_constant_s: 0.0}}
initial:
  joints_deg: {l_knee: -20, torso_pitch: 5}
  standing: false
  base_position_m: [0.1, 0.2, 0.8]
  base_rpy_deg: [0, 0, 90]
posture_hold: {kp_Nmprad: 50, kd_Nmsprad: 1, gravity_compensation: off}
pushes:
  - {link: l_sole, point_m: [0.05, 0, 0], direction: [3, 4, 0], force_N: 10, start_s: 1,
     duration_s: 0.05}
  - {direction: [0, 0, -2], impulse_Ns: 2, start_s: 0.5, duration_s: 0.2}
sensors:
  seed: 7
  ft_force_N: {noise_std: 1.0, bias: 0.5, quantum: 0.1}
  ft_measure_direction: parent_to_child
mismatch:
  realistic_placeholders: true
  all: {mass_scale: 1.02}
  bodies: {chest: {mass_scale: 1.1, inertia_scale: 0.9}}
fall: {min_base_height_m: 0.25, max_tilt_deg: 30, touch_margin_m: 0.01}
)",
                                    "full.yaml");
  const model::Model& m = model::icub_model();
  EXPECT_EQ(s.duration_s, 2.5);
  EXPECT_EQ(s.sim.period_s, 0.002);
  EXPECT_EQ(s.sim.substeps, 8);
  EXPECT_FALSE(s.sim.gravity);
  EXPECT_EQ(s.sim.contact.normal_stiffness_Npm, 2.0e5);
  EXPECT_EQ(s.sim.contact.friction_coefficient, 0.6);
  EXPECT_EQ(s.sim.contact.normal_damping_Nspm, ContactParams{}.normal_damping_Nspm);
  EXPECT_FALSE(s.sim.joints.damping_from_urdf);
  EXPECT_EQ(s.sim.joints.actuator_time_constant_s, 0.0);
  EXPECT_NEAR(s.initial.q_joints_rad[model::joint_index("l_knee")],
              -20.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(s.initial.q_joints_rad[model::joint_index("r_knee")],
            home_posture_rad()[model::joint_index("r_knee")]);
  EXPECT_FALSE(s.initial.standing);
  EXPECT_EQ(s.initial.base_position_m, model::Vec3(0.1, 0.2, 0.8));
  EXPECT_NEAR(s.initial.base_rpy_rad.z(), std::numbers::pi / 2.0, 1e-15);
  EXPECT_EQ(s.hold.gravity_compensation, GravityCompensation::kOff);
  EXPECT_EQ(s.hold.gains.kp_Nmprad, 50.0);
  ASSERT_EQ(s.pushes.size(), 2u);
  EXPECT_EQ(s.pushes[0].link, "l_sole");
  EXPECT_TRUE(s.pushes[0].push.direction_W.isApprox(model::Vec3(0.6, 0.8, 0.0), 1e-15));
  EXPECT_EQ(s.pushes[1].push.direction_W, model::Vec3(0.0, 0.0, -1.0));
  EXPECT_DOUBLE_EQ(s.pushes[1].push.force_N, 10.0) << "impulse 2 N s over 0.2 s";
  EXPECT_EQ(s.pushes[1].link, "chest") << "the default link";
  EXPECT_EQ(s.sensors.seed, 7u);
  EXPECT_EQ(s.sensors.ft_force_N.quantum, 0.1);
  EXPECT_EQ(s.sensors.ft_measure_direction, FtMeasureDirection::kParentToChild);
  EXPECT_TRUE(s.mismatch.realistic_placeholders);
  const int chest = m.frame_body[model::index(model::Frame::kChest)];
  EXPECT_EQ(s.mismatch.mass_scale[chest], 1.1);
  EXPECT_EQ(s.mismatch.inertia_scale[chest], 0.9);
  EXPECT_EQ(s.mismatch.mass_scale[0], 1.02) << "all, then the per-body entries";
  EXPECT_EQ(s.fall.max_tilt_deg, 30.0);

  // A push on a frame: its point is given in that frame, stored in the body's URDF frame.
  const Push& p = s.pushes[0].push;
  const int sole = model::index(model::Frame::kLeftSole);
  EXPECT_EQ(p.body, m.frame_body[sole]);
  model::Data d;
  model::forward_kinematics(m, d, model::neutral_configuration());
  const model::Vec3 expected = d.X_WF[sole].act(model::Vec3(0.05, 0.0, 0.0));
  const model::Vec3 got = d.X_WB[p.body].act(m.R_BA[p.body].transpose() * p.p_BPoint);
  EXPECT_LT((got - expected).norm(), 1e-14);
}

TEST(Scenario, ErrorsNameTheFileTheFieldAndTheExpectation) {
  expect_message("unknown_key", "sim:\n  substep: 4\n", "sim.substep",
                 {"unknown key 'substep'", "substeps", "period_s"});
  expect_message("unknown_top_key", "duraton_s: 3\n", "duraton_s",
                 {"unknown key 'duraton_s'", "duration_s"});
  expect_message("unknown_push_key",
                 "pushes:\n  - {direction: [0, 1, 0], force_N: 1, start_s: 0, dur: 1}\n",
                 "pushes[0].dur", {"unknown key 'dur'", "duration_s"});
  expect_message("wrong_type", "duration_s: abc\n", "duration_s",
                 {"found 'abc'", "expected a number in (0, 3600] s"});
  expect_message("wrong_type_map", "sim: 3\n", "sim", {"found '3'", "expected a map"});
  expect_message("bad_substeps", "sim: {substeps: 2.5}\n", "sim.substeps",
                 {"found '2.5'", "expected an integer in [1, 1000]"});
  expect_message("zero_substeps", "sim: {substeps: 0}\n", "sim.substeps",
                 {"expected an integer in [1, 1000]"});
  expect_message("wrong_type_bool", "sim: {gravity: maybe}\n", "sim.gravity",
                 {"'maybe'", "true or false"});
  expect_message("short_vector", "pushes:\n  - {direction: [1, 0], force_N: 1, start_s: 0}\n",
                 "pushes[0].direction", {"found [1, 0]", "expected a list of 3 numbers"});
  expect_message("unknown_joint", "initial:\n  joints_deg: {l_knee2: 10}\n",
                 "initial.joints_deg.l_knee2", {"unknown joint 'l_knee2'", "l_knee"});
  expect_message("joint_limits", "initial:\n  joints_deg: {l_knee: 30}\n",
                 "initial.joints_deg.l_knee", {"found '30'", "within the joint's limits"});
  expect_message("bad_direction",
                 "pushes:\n  - {direction: [0, 1, 0], force_N: 1, start_s: 0}\n"
                 "  - {direction: [0, 0, 0], force_N: 1, start_s: 0}\n",
                 "pushes[1].direction", {"found [0, 0, 0]", "expected a non-zero direction"});
  expect_message("no_direction", "pushes:\n  - {force_N: 1, start_s: 0}\n", "pushes[0].direction",
                 {"expected a list of 3 numbers"});
  expect_message("force_and_impulse",
                 "pushes:\n  - {direction: [0, 1, 0], force_N: 1, impulse_Ns: 1, start_s: 0}\n",
                 "pushes[0]", {"both force_N and impulse_Ns", "exactly one of"});
  expect_message("impulse_over_duration",
                 "pushes:\n  - {direction: [0, 1, 0], impulse_Ns: 1e308, start_s: 0,"
                 " duration_s: 1e-10}\n",
                 "pushes[0].impulse_Ns", {"found '1e308'", "a number in [0, 1000] N s"});
  expect_message("unknown_link",
                 "pushes:\n  - {link: chst, direction: [0, 1, 0], force_N: 1, start_s: 0}\n",
                 "pushes[0].link", {"unknown link 'chst'", "chest", "l_sole"});
  expect_message("negative_duration", "duration_s: -1\n", "duration_s",
                 {"found '-1'", "expected a number in (0, 3600] s"});
  expect_message("negative_push_duration",
                 "pushes:\n  - {direction: [0, 1, 0], force_N: 1, start_s: 0, duration_s: -0.1}\n",
                 "pushes[0].duration_s", {"found '-0.1'", "a number in (0, 10] s"});
  expect_message("negative_drop", "initial: {drop_height_m: -0.05}\n", "initial.drop_height_m",
                 {"a number in [0, 1] m"});
  expect_message("unknown_body", "mismatch:\n  bodies: {torso: {mass_scale: 1.1}}\n",
                 "mismatch.bodies.torso", {"unknown body 'torso'", "torso_1"});
  expect_message("bad_scale", "mismatch:\n  all: {mass_scale: 0}\n", "mismatch.all.mass_scale",
                 {"a number in [0.01, 100]"});
  expect_message("bad_enum", "posture_hold: {gravity_compensation: yes}\n",
                 "posture_hold.gravity_compensation", {"live, frozen, off"});
  expect_message("pose_with_standing", "initial: {base_position_m: [0, 0, 1]}\n",
                 "initial.base_position_m", {"standing: false"});
  expect_message("negative_seed", "sensors: {seed: -3}\n", "sensors.seed",
                 {"an integer in [0, 18446744073709551615]"});
  expect_message("sensor_channel_key", "sensors: {imu_gyro_radps: {sigma: 1}}\n",
                 "sensors.imu_gyro_radps.sigma", {"unknown key 'sigma'", "noise_std"});
}

TEST(Scenario, APushThatCannotBeAppliedWholeIsRefused) {
  // Shorter than one physics sub-step (1 ms / 4 by default).
  expect_message("short_push",
                 "pushes:\n  - {direction: [0, 1, 0], force_N: 1, start_s: 1, duration_s: 1e-4}\n",
                 "pushes[0].duration_s",
                 {"found 0.0001 s", "at least one physics sub-step", "0.00025 s"});
  expect_message("late_push",
                 "duration_s: 2\npushes:\n  - {direction: [0, 1, 0], force_N: 1, start_s: 1.95, "
                 "duration_s: 0.1}\n",
                 "pushes[0].start_s", {"a push to 2.05 s", "duration_s = 2 s"});
  EXPECT_EQ(parse_scenario("duration_s: 2\npushes:\n  - {direction: [0, 1, 0], force_N: 1, "
                           "start_s: 1.9, duration_s: 0.1}\n",
                           "ok.yaml")
                .pushes.size(),
            1u);
}

// The dump (`sim --print-config`) holds every key and reads back as the same scenario: its own
// text again, for every shipped example.
TEST(Scenario, TheDumpReadsBackAsTheSameScenario) {
  for (const fs::path& f : example_scenarios()) {
    SCOPED_TRACE(f.string());
    const std::string dump = scenario_yaml(load_scenario(f.string()));
    EXPECT_EQ(scenario_yaml(parse_scenario(dump, "dump.yaml")), dump);
    EXPECT_NE(dump.find("\n  substeps: "), std::string::npos);
    EXPECT_NE(dump.find("\n    friction_coefficient: "), std::string::npos);
  }
  const Scenario s = parse_scenario(
      "duration_s: 2.5\nsim: {substeps: 7}\nsensors: {seed: 18446744073709551615}\n"
      "pushes:\n  - {direction: [0, 2, 0], impulse_Ns: 3, start_s: 1, duration_s: 0.2}\n",
      "in.yaml");
  const std::string dump = scenario_yaml(s);
  for (const char* part : {"duration_s: 2.5\n", "  substeps: 7\n", "  seed: 18446744073709551615\n",
                           "    direction: [0, 1, 0]\n", "    force_N: 15\n"}) {
    EXPECT_NE(dump.find(part), std::string::npos) << part << " not in\n" << dump;
  }
  EXPECT_EQ(scenario_yaml(parse_scenario(dump, "dump.yaml")), dump);
}

TEST(Scenario, ErrorsGiveTheLine) {
  std::string file;
  const std::string msg = load_error("line", "duration_s: 1\nsim:\n  substeps: x\n", &file);
  EXPECT_EQ(msg.rfind(file + ":3:", 0), 0u) << msg;
}

TEST(Scenario, SyntaxErrorsAndMissingFilesNameTheFile) {
  std::string file;
  const std::string msg = load_error("syntax", "sim: {substeps: 4\n", &file);
  EXPECT_EQ(msg.rfind(file + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;

  const std::string missing = (fs::temp_directory_path() / "icub_no_such_scenario.yaml").string();
  try {
    load_scenario(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(missing + ": cannot open", 0), 0u) << m;
  }
}

// ---------------------------------------------------------------------------------------------
// Model mismatch.

TEST(ModelMismatch, IdentityKeepsTheModelBitForBit) {
  const model::Model& nominal = model::icub_model();
  const model::Model m = perturbed_model(nominal, ModelMismatch{});
  for (int b = 0; b < model::kNumBodies; ++b) {
    EXPECT_EQ(m.inertia[b].m, nominal.inertia[b].m);
    EXPECT_EQ(m.inertia[b].h, nominal.inertia[b].h);
    EXPECT_EQ(m.inertia[b].I, nominal.inertia[b].I);
  }
  EXPECT_EQ(m.total_mass_kg, nominal.total_mass_kg);
}

TEST(ModelMismatch, ScalesKeepTheCentreOfMassAndTheTotalMassConsistent) {
  const model::Model& nominal = model::icub_model();
  ModelMismatch mm;
  const int chest = nominal.frame_body[model::index(model::Frame::kChest)];
  mm.mass_scale[chest] = 1.2;
  mm.inertia_scale[chest] = 0.5;
  mm.mass_scale[0] = 0.9;
  const model::Model m = perturbed_model(nominal, mm);
  double total = 0.0;
  for (int b = 0; b < model::kNumBodies; ++b) {
    total += m.inertia[b].m;
    EXPECT_NEAR(m.inertia[b].m, mm.mass_scale[b] * nominal.inertia[b].m, 1e-15);
    EXPECT_LT((m.inertia[b].com() - nominal.inertia[b].com()).norm(), 1e-15) << b;
  }
  EXPECT_NEAR(m.total_mass_kg, total, 1e-12);
  // Inertia about the CoM scaled by 0.5 for the chest.
  auto I_com = [](const model::Inertia& in) {
    const model::Vec3 c = in.com();
    return model::Mat3(in.I + in.m * model::skew(c) * model::skew(c));
  };
  EXPECT_LT((I_com(m.inertia[chest]) - 0.5 * I_com(nominal.inertia[chest])).norm(), 1e-14);
  EXPECT_LT((I_com(m.inertia[0]) - I_com(nominal.inertia[0])).norm(), 1e-14) << "mass scale alone";
}

TEST(ModelMismatch, RealisticPlaceholdersSwapTheGazeboInertias) {
  const model::Model& nominal = model::icub_model();
  ModelMismatch mm;
  mm.realistic_placeholders = true;
  const model::Model m = perturbed_model(nominal, mm);
  ASSERT_EQ(model::generated::kNumPlaceholderLinks, 18);
  std::array<double, model::kNumBodies> shift{};
  for (int k = 0; k < model::generated::kNumPlaceholderLinks; ++k) {
    const auto& p = model::generated::kPlaceholderLinks[k];
    const double I_cube = placeholder_cube_inertia(p.mass);
    // Solid cube of water-like density: s = cbrt(m / 1000), I = m s^2 / 6.
    const double s = std::cbrt(p.mass / 1000.0);
    EXPECT_NEAR(I_cube, p.mass * s * s / 6.0, 1e-18);
    EXPECT_LT(I_cube, 0.001) << p.link;
    shift[p.body] += I_cube - p.I_diag;
  }
  for (int b = 0; b < model::kNumBodies; ++b) {
    EXPECT_EQ(m.inertia[b].m, nominal.inertia[b].m);
    EXPECT_EQ(m.inertia[b].h, nominal.inertia[b].h);
    const model::Mat3 expected = nominal.inertia[b].I + shift[b] * model::Mat3::Identity();
    EXPECT_LT((m.inertia[b].I - expected).norm(), 1e-15) << b;
    // Still a physical rigid body: positive definite about its CoM.
    const model::Vec3 c = m.inertia[b].com();
    const model::Mat3 I_com = m.inertia[b].I + m.inertia[b].m * model::skew(c) * model::skew(c);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<model::Mat3>(I_com).eigenvalues().minCoeff(), 0.0) << b;
  }
  EXPECT_EQ(m.total_mass_kg, nominal.total_mass_kg);
}

TEST(ModelMismatch, RejectsNonPositiveScales) {
  ModelMismatch mm;
  mm.mass_scale[3] = 0.0;
  EXPECT_THROW(perturbed_model(model::icub_model(), mm), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Settled standing placement and fall detection.

TEST(ScenarioPlacement, SettledStandingCarriesTheWeightWithoutMoment) {
  const model::Model& m = model::icub_model();
  const SimConfig cfg;
  const model::ConfigVector q = settled_standing_configuration(m, cfg, home_posture_rad());
  model::Data d;
  model::forward_kinematics(m, d, q);
  model::center_of_mass(m, d);
  double fz = 0.0, mx = 0.0, my = 0.0, mean_depth = 0.0;
  for (int k = 0; k < kNumContacts; ++k) {
    const model::Vec3 p = model::frame_pose(d, model::sole_frame(static_cast<model::Foot>(k / 4)))
                              .act(Simulator::contact_corner(k));
    EXPECT_LT(p.z(), 0.0) << "corner " << k << " in contact";
    const double f = cfg.contact.normal_stiffness_Npm * std::max(0.0, -p.z());
    fz += f;
    mx += (p.y() - d.p_WCom.y()) * f;
    my -= (p.x() - d.p_WCom.x()) * f;
    mean_depth += -p.z() / kNumContacts;
  }
  const double weight = m.total_mass_kg * 9.81;
  EXPECT_NEAR(fz, weight, 1e-6 * weight);
  EXPECT_NEAR(mx, 0.0, 1e-6 * weight * 0.1);
  EXPECT_NEAR(my, 0.0, 1e-6 * weight * 0.1);
  EXPECT_NEAR(mean_depth, weight / (kNumContacts * cfg.contact.normal_stiffness_Npm), 1e-9);
  // The joints are untouched.
  EXPECT_EQ(q.tail<model::kNumJoints>(), home_posture_rad());
}

TEST(FallDetector, StandingIsNoFallAndEachConditionIsSeen) {
  const model::Model& m = model::icub_model();
  const FallThresholds th;
  model::Data d;
  model::ConfigVector q = settled_standing_configuration(m, SimConfig{}, home_posture_rad());
  model::forward_kinematics(m, d, q);
  const FallStatus standing = detect_fall(m, d, th);
  EXPECT_FALSE(standing.fallen) << to_string(standing.reason);
  EXPECT_GT(standing.base_height_m, 0.6);
  EXPECT_LT(standing.tilt_deg, 10.0);

  // Tilted 60 deg about x, high above the ground.
  model::ConfigVector tilted = q;
  tilted[2] += 1.0;
  const Eigen::Quaterniond r(
      Eigen::AngleAxisd(60.0 * std::numbers::pi / 180.0, model::Vec3::UnitX()) *
      Eigen::Quaterniond(q[6], q[3], q[4], q[5]));
  tilted.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
  model::forward_kinematics(m, d, tilted);
  EXPECT_EQ(detect_fall(m, d, th).reason, FallReason::kBaseTilted);

  // Sunk 0.4 m: the base is low.
  model::ConfigVector low = q;
  low[2] -= 0.4;
  model::forward_kinematics(m, d, low);
  EXPECT_EQ(detect_fall(m, d, th).reason, FallReason::kBaseLow);

  // Sunk 0.2 m with the base-height check off: the shins touch, the feet do not count.
  FallThresholds no_height = th;
  no_height.min_base_height_m = -1.0;
  model::ConfigVector sunk = q;
  sunk[2] -= 0.2;
  model::forward_kinematics(m, d, sunk);
  const FallStatus touching = detect_fall(m, d, no_height);
  EXPECT_EQ(touching.reason, FallReason::kLinkTouching);
  const int left_foot = m.frame_body[model::index(model::Frame::kLeftSole)];
  const int right_foot = m.frame_body[model::index(model::Frame::kRightSole)];
  EXPECT_NE(touching.body, left_foot);
  EXPECT_NE(touching.body, right_foot);
}

}  // namespace
}  // namespace icub::sim
