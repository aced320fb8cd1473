// hil/sil/fault_scenario.hpp: every shipped fault file (hil/experiments/faults/*.yaml) loads, is
// named after its file and together they cover the fault matrix (docs/FAULTS.md); bad files give
// messages that name the file, line, column, field and what was expected.
#include "hil/sil/fault_scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

std::vector<std::string> shipped_files() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(ICUB_HIL_FAULTS_DIR)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string error_of(const std::string& text) {
  try {
    parse_fault_scenario(text, "bad.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(FaultScenario, EveryShippedFileLoadsAndTheyCoverTheFaultList) {
  const std::vector<std::string> files = shipped_files();
  ASSERT_EQ(files.size(), 44u);
  std::map<FaultKind, int> kinds;
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    FaultScenario s;
    ASSERT_NO_THROW(s = load_fault_scenario(f));
    EXPECT_EQ(s.name, std::filesystem::path(f).stem().string());
    EXPECT_FALSE(s.description.empty());
    ++kinds[s.kind];
    if (s.expect.reaction == FaultReaction::kSafeStop) {
      EXPECT_FALSE(s.expect.recovers);
    }
    std::printf("[fault-scenario] %-22s %-20s %-12s recovers %d bound %g s\n", s.name.c_str(),
                fault_kind_name(s.kind), fault_reaction_name(s.expect.reaction), s.expect.recovers,
                s.expect.detection_bound_s);
  }
  for (int k = 0; k < kNumFaultKinds; ++k) {
    EXPECT_GE(kinds[static_cast<FaultKind>(k)], 1) << fault_kind_name(static_cast<FaultKind>(k));
  }
  EXPECT_EQ(kinds[FaultKind::kFrameLoss], 2) << "1% and 10%";
  // Late frames: 3 cycles ridden through; 12, 15, 20 and 50 cycles a silent board's safe stop.
  EXPECT_EQ(kinds[FaultKind::kLateFrames], 5);
  for (const int d : {12, 15, 20, 50}) {
    const std::string name = "late_frames_" + std::to_string(d) + "ms";
    const FaultScenario late =
        load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/" + name + ".yaml");
    EXPECT_EQ(late.parameters.delay_cycles, d) << name;
    EXPECT_EQ(late.where.bus_index, -1) << name;
    EXPECT_EQ(late.where.direction, FrameDirection::kToHost) << name;
    EXPECT_EQ(late.expect.reaction, FaultReaction::kSafeStop) << name;
    EXPECT_DOUBLE_EQ(late.expect.detection_bound_s, 0.012) << name;
  }
  // The requirement: the push experiment still recovers under 1% random loss.
  const FaultScenario loss =
      load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/loss_1pct.yaml");
  EXPECT_DOUBLE_EQ(loss.parameters.probability, 0.01);
  EXPECT_EQ(loss.where.bus_index, -1);
  EXPECT_EQ(loss.where.direction, FrameDirection::kBoth);
  EXPECT_EQ(loss.when.from, FaultClock::kRun);
  EXPECT_TRUE(loss.expect.recovers);
  EXPECT_EQ(loss.expect.reaction, FaultReaction::kRideThrough);
}

TEST(FaultScenario, FieldsAreRead) {
  const FaultScenario c =
      load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/corrupt_payload.yaml");
  EXPECT_EQ(c.where.id_mask, 0x70F);
  EXPECT_EQ(c.where.id_match, 0x100);
  EXPECT_EQ(c.where.direction, FrameDirection::kToHost);
  const FaultScenario j =
      load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/encoder_jump.yaml");
  EXPECT_EQ(j.where.joint_index, model::joint_index("l_hip_roll"));
  EXPECT_EQ(j.when.duration_cycles, 5);
  EXPECT_DOUBLE_EQ(j.when.duration_s, 0.005);
  EXPECT_DOUBLE_EQ(j.parameters.offset_rad, 0.1);
  const FaultScenario b = load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/bus_off.yaml");
  EXPECT_EQ(b.where.bus, "left_hip");
  EXPECT_EQ(b.where.bus_index, 3);
  EXPECT_EQ(b.where.node, "host");
  EXPECT_DOUBLE_EQ(b.when.start_s, -0.5);
  EXPECT_EQ(b.when.from, FaultClock::kPush);
  EXPECT_DOUBLE_EQ(b.expect.detection_bound_s, 0.001);
  const FaultScenario f = load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/ft_spike.yaml");
  EXPECT_EQ(f.where.sensor_id, firmware_if::Sensor::kLeftFootFt);
  EXPECT_DOUBLE_EQ(f.parameters.force_N[2], 700.0);
  EXPECT_EQ(f.parameters.frames, 5);
  EXPECT_EQ(f.expect.reaction, FaultReaction::kDegrade);
  const FaultScenario m =
      load_fault_scenario(std::string(ICUB_HIL_FAULTS_DIR) + "/babbling_node.yaml");
  EXPECT_EQ(m.parameters.id, 0);
  EXPECT_EQ(m.parameters.frames_per_cycle, 16);
}

TEST(FaultScenario, BadFilesNameFileLineFieldAndExpectation) {
  const std::string ok_expect =
      "expect: {reaction: ride_through, recovers: true, outcome: standing}\n";
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"name: x\nfault: frame_los\n" + ok_expect,
       "bad.yaml:2:8: fault: found unknown fault 'frame_los', expected one of frame_loss, "
       "loss_burst, late_frames, duplicated_frames, corrupt_payload, wrong_dlc, "
       "silent_joint_board, board_reset, overcurrent, encoder_jump, encoder_out_of_range, "
       "ft_spike, ft_loss, imu_loss, bus_off, babbling_node, controller_overrun"},
      {"name: x\nfault: frame_loss\nwhere: {bus: left_leg}\nparameters: {probability: 0.1}\n" +
           ok_expect,
       "bad.yaml:3:14: where.bus: found unknown bus 'left_leg', expected all or a bus of "
       "firmware_if/topologies/icub_1khz.yaml (built in): torso, left_arm, right_arm, left_hip, "
       "left_knee_ankle, right_hip, right_knee_ankle, feet_ft, imu"},
      {"name: x\nfault: frame_loss\nwhere: {bus: all}\nparameters: {probability: 1.5}\n" +
           ok_expect,
       "bad.yaml:4:27: parameters.probability: found '1.5', expected a number in (0, 1] (a "
       "probability)"},
      {"name: x\nfault: frame_loss\nwhere: {bus: all}\n" + ok_expect,
       "bad.yaml:1:1: parameters: found nothing, expected a map with probability (fault "
       "frame_loss)"},
      {"name: x\nfault: loss_burst\nwhere: {bus: all}\nparameters: {burst_cycles: 5}\n" + ok_expect,
       "bad.yaml:4:13: parameters.burst_period_cycles: found nothing, expected a value (fault "
       "loss_burst needs parameters.burst_period_cycles)"},
      {"name: x\nfault: silent_joint_board\nwhere: {joint: r_knee, bus: torso}\n" + ok_expect,
       "bad.yaml:3:24: where.bus: found unknown key 'bus', expected one of joint (fault "
       "silent_joint_board)"},
      {"name: x\nfault: overcurrent\nwhere: {joint: r_kne}\n" + ok_expect,
       "bad.yaml:3:16: where.joint: found unknown joint 'r_kne', expected one of torso_pitch"},
      {"name: x\nfault: ft_loss\nwhere: {sensor: imu}\n" + ok_expect,
       "bad.yaml:3:17: where.sensor: found 'imu', expected l_foot_ft or r_foot_ft"},
      {"name: x\nfault: ft_spike\nwhere: {sensor: l_foot_ft}\nparameters: {frames: 2}\n" +
           ok_expect,
       "bad.yaml:4:13: parameters: found no force_N or torque_Nm, expected a non-zero spike in "
       "force_N or torque_Nm"},
      {"name: x\nfault: bus_off\nwhere: {bus: torso, node: l_knee}\n" + ok_expect,
       "bad.yaml:3:27: where.node: found 'l_knee', not on bus 'torso', expected one of host, "
       "torso_pitch, torso_roll, torso_yaw"},
      {"name: x\nfault: imu_loss\nwhen: {from: run, start_s: -1}\n" + ok_expect,
       "bad.yaml:3:28: when.start_s: found '-1', expected a number in [0, 3600] s"},
      {"name: x\nfault: imu_loss\nwhen: {duration_s: 1, duration_cycles: 3}\n" + ok_expect,
       "bad.yaml:3:40: when.duration_cycles: found both duration_s and duration_cycles, "
       "expected one of them (or neither: to the end of the run)"},
      {"name: x\nfault: imu_loss\nexpect: {reaction: stop, recovers: false, outcome: crane}\n",
       "bad.yaml:3:20: expect.reaction: found 'stop', expected ride_through, degrade or "
       "safe_stop"},
      {"name: x\nfault: imu_loss\nexpect: {reaction: safe_stop, recovers: true, outcome: crane}\n",
       "bad.yaml:3:41: expect.recovers: found true with reaction safe_stop, expected false (the "
       "safe stop does not recover the push: docs/decisions.md)"},
      {"name: x\nfault: imu_loss\n",
       "bad.yaml:1:1: expect: found nothing, expected a map with reaction, recovers and outcome"},
      {"name: x\nfault: imu_loss\nexpect: {reaction: safe_stop, recovers: false}\n",
       "bad.yaml:3:9: expect.outcome: found nothing, expected standing, crane or not_capturable "
       "(docs/FAULTS.md, the matrix)"},
      {"name: x\nfault: imu_loss\nexpect: {reaction: degrade, recovers: false, outcome: fall}\n",
       "bad.yaml:3:55: expect.outcome: found 'fall', expected standing, crane or not_capturable"},
      {"name: x\nfault: imu_loss\nexpect: {reaction: degrade, recovers: true, outcome: crane}\n",
       "bad.yaml:3:39: expect.recovers: found true with outcome crane, expected false (a "
       "recovered push ends standing)"},
      {"name: x\nfault: imu_loss\nexpect: {reaction: degrade, recovers: false, outcome: crane, "
       "judge_after_s: 0.5}\n",
       "bad.yaml:3:77: expect.judge_after_s: found '0.5', expected a finite number >= 1 (s: "
       "standing needs a second of slow CoM, sim/standing.hpp)"},
      {"name: x\nfault: imu_loss\nwhen: {from: step}\n" + ok_expect,
       "bad.yaml:3:14: when.from: found 'step', expected run (from the start of the run), push "
       "(from the push's start), trigger or touchdown (from the step's)"},
      {"name: x\nfault: frame_loss\nwhere: {bus: all}\nparameters: {probability: 0.1}\n"
       "also:\n  - {fault: corrupt_payload, where: {bus: all}, parameters: {probability: 0.1}}\n" +
           ok_expect,
       "bad.yaml:6:13: also[0].fault: found a second frame fault, expected at most one frame "
       "fault per scenario"},
      {"name: x\nfault: imu_loss\nalso:\n  - {fault: overcurrent, where: {joint: r_kne}}\n" +
           ok_expect,
       "bad.yaml:4:41: also[0].where.joint: found unknown joint 'r_kne', expected one of"},
      {"name: x\nfault: imu_loss\nalso:\n  - {fault: imu_loss, when: {from: run, start_s: -1}}\n" +
           ok_expect,
       "bad.yaml:4:50: also[0].when.start_s: found '-1', expected a number in [0, 3600] s"},
      {"name: x\nfault: imu_loss\nalso:\n  - {fault: imu_loss, surprise: 1}\n" + ok_expect,
       "bad.yaml:4:23: also[0].surprise: found unknown key 'surprise', expected one of fault, "
       "where, when, parameters, detection_bound_s"},
      {"name: x\nfault: imu_loss\nalso: []\n" + ok_expect,
       "bad.yaml:3:7: also: found [], expected a non-empty list of faults"},
      {"name: x\nfault: controller_overrun\nparameters: {overrun_cycles: 0}\n" + ok_expect,
       "bad.yaml:3:30: parameters.overrun_cycles: found '0', expected an integer in [1, 100000]"},
      {"name: x\nfault: controller_overrun\nwhere: {bus: torso}\nparameters: {overrun_cycles: "
       "1}\n" +
           ok_expect,
       "bad.yaml:3:8: where: found a map, expected nothing: fault controller_overrun takes no "
       "where"},
      {"name: x\nfault: frame_loss\nwhere: {bus: all, id_mask: 0x700, id_match: 0x10F}\n"
       "parameters: {probability: 0.1}\n" +
           ok_expect,
       "bad.yaml:3:45: where.id_match: found '0x10F', expected bits only where where.id_mask "
       "has them (no frame could match)"},
      {"name: x\nfault: imu_loss\nsurprise: 1\n" + ok_expect,
       "bad.yaml:3:1: surprise: found unknown key 'surprise', expected one of name, description, "
       "fault, where, when, parameters, also, expect"},
      {"name: [x\n", "bad.yaml:2:1: YAML syntax error"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string got = error_of(c.text);
    EXPECT_EQ(got.substr(0, c.message.size()), c.message) << got;
  }
}

// Several faults in one scenario (also:), each read as the first; the event clocks.
TEST(FaultScenario, ASecondFaultAndTheEventClocksAreRead) {
  const FaultScenario s = parse_fault_scenario(
      "name: two\nfault: imu_loss\nwhen: {from: trigger, start_s: -0.02}\n"
      "also:\n"
      "  - {fault: frame_loss, where: {bus: all}, when: {from: run, start_s: 0},\n"
      "     parameters: {probability: 0.1, seed: 9}}\n"
      "  - {fault: board_reset, where: {joint: r_knee}, when: {from: touchdown, start_s: 0},\n"
      "     detection_bound_s: 0.012}\n"
      "expect: {reaction: safe_stop, recovers: false, outcome: not_capturable, "
      "judge_after_s: 30}\n",
      "two.yaml");
  EXPECT_EQ(s.kind, FaultKind::kImuLoss);
  EXPECT_EQ(s.when.from, FaultClock::kTrigger);
  EXPECT_DOUBLE_EQ(s.when.start_s, -0.02);
  ASSERT_EQ(fault_count(s), 3u);
  EXPECT_EQ(s.also[0].kind, FaultKind::kFrameLoss);
  EXPECT_EQ(s.also[0].parameters.seed, 9u);
  EXPECT_EQ(s.also[1].when.from, FaultClock::kTouchdown);
  EXPECT_EQ(s.expect.outcome, FaultOutcome::kNotCapturable);
  EXPECT_DOUBLE_EQ(s.expect.judge_after_s, 30.0);
  const FaultScenario reset = single_fault(s, 2);
  EXPECT_EQ(reset.kind, FaultKind::kBoardReset);
  EXPECT_EQ(reset.where.joint_index, model::joint_index("r_knee"));
  EXPECT_DOUBLE_EQ(reset.expect.detection_bound_s, 0.012);
  EXPECT_TRUE(reset.also.empty());
  EXPECT_EQ(single_fault(s, 0).kind, FaultKind::kImuLoss);
  EXPECT_THROW((void)single_fault(s, 3), std::out_of_range);
  EXPECT_STREQ(fault_clock_name(FaultClock::kTouchdown), "touchdown");
  EXPECT_STREQ(fault_outcome_name(FaultOutcome::kCrane), "crane");
  // Without judge_after_s: 5 s.
  EXPECT_DOUBLE_EQ(parse_fault_scenario("name: x\nfault: imu_loss\nexpect: {reaction: degrade, "
                                        "recovers: false, outcome: crane}\n",
                                        "x.yaml")
                       .expect.judge_after_s,
                   5.0);
}

TEST(FaultScenario, TheNameMustBeTheFilesAndAMissingFileIsNamed) {
  const std::string path = ::testing::TempDir() + "/not_its_name.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(
        "name: imu_loss\nfault: imu_loss\nexpect: {reaction: safe_stop, recovers: false, "
        "outcome: standing}\n",
        f);
    std::fclose(f);
  }
  try {
    load_fault_scenario(path);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path +
                                         ":1:7: name: found 'imu_loss', expected the file's own "
                                         "name 'not_its_name' (one file per fault)");
  }
  std::filesystem::remove(path);
  try {
    load_fault_scenario("/nonexistent/x.yaml");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/x.yaml: cannot open the fault scenario file (YAML, docs/FAULTS.md) "
              "(missing or unreadable: No such file or directory)");
  }
}

}  // namespace
}  // namespace icub::hil
