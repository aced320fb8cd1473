// The fault matrix (hil/experiments/fault_matrix.hpp, docs/FAULTS.md): every shipped scenario of
// hil/experiments/faults/ injected into the paper's push experiment over CAN in lockstep. Per
// fault: detected within its documented bound (where it has one), the documented reaction (ride
// through, degrade, or a safe stop within the ride-through allowance of the detection), no
// non-finite or over-limit torque ever commanded, and the push recovered where the scenario
// requires it (1% random loss among them). The table and the JSON have a row per scenario.
#include "hil/experiments/fault_matrix.hpp"

#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace icub::hil {
namespace {

class FaultMatrix : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() { push_s_ = push_start_s(PushExperiment{}); }
  static double push_s_;
};
double FaultMatrix::push_s_ = -1.0;

TEST_P(FaultMatrix, DetectedReactedBoundedRecovered) {
  const FaultScenario s = load_fault_scenario(GetParam());
  const FaultMatrixRow r = run_fault_scenario(s, PushExperiment{}, push_s_);
  std::printf("%s", format_fault_matrix({r}).c_str());
  EXPECT_GE(r.observed.start_s, 0.0);
  EXPECT_TRUE(r.detected_ok) << r.why;
  EXPECT_TRUE(r.reaction_ok) << r.why;
  EXPECT_TRUE(r.torques_ok) << r.why;
  EXPECT_LE(r.observed.worst_torque_ratio, 1.0);
  EXPECT_TRUE(r.recovery_ok) << r.why;
  const bool random_corruption =
      s.kind == FaultKind::kCorruptPayload || s.kind == FaultKind::kWrongDlc;
  if (s.expect.detection_bound_s >= 0.0 && !random_corruption) {
    EXPECT_GE(r.latency_s, 0.0);
    EXPECT_LE(r.latency_s, s.expect.detection_bound_s + 1e-9);
  }
  if (random_corruption) {
    EXPECT_TRUE(r.observed.detections_in_the_hit_period);
  }
  if (s.expect.reaction == FaultReaction::kSafeStop) {
    EXPECT_GE(r.observed.safe_stop_s, r.observed.start_s);
    EXPECT_FALSE(r.push.recovered);
  } else {
    EXPECT_LT(r.observed.safe_stop_s, 0.0);
  }
}

std::vector<std::string> scenarios() { return shipped_fault_scenarios(); }

std::string name_of(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(info.param.find_last_of('/') + 1);
  n = n.substr(0, n.find('.'));
  for (char& c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(Shipped, FaultMatrix, ::testing::ValuesIn(scenarios()), name_of);

TEST(FaultMatrixReport, EveryShippedFaultKindHasARowInTheTableAndTheJson) {
  const std::vector<std::string> paths = shipped_fault_scenarios();
  ASSERT_GE(paths.size(), 17u);
  std::vector<bool> kinds(kNumFaultKinds, false);
  for (const std::string& p : paths) kinds[static_cast<int>(load_fault_scenario(p).kind)] = true;
  for (int k = 0; k < kNumFaultKinds; ++k) {
    EXPECT_TRUE(kinds[k]) << fault_kind_name(static_cast<FaultKind>(k));
  }
  // The report's shape, on one short scenario.
  FaultMatrixRow row;
  row.scenario = load_fault_scenario(paths.front());
  const std::string table = format_fault_matrix({row, row});
  EXPECT_NE(table.find("fault matrix: 0 of 2 scenarios pass"), std::string::npos) << table;
  const nlohmann::json json = nlohmann::json::parse(fault_matrix_json({row, row}));
  ASSERT_EQ(json.at("scenarios").size(), 2u);
  for (const nlohmann::json& r : json.at("scenarios")) {
    EXPECT_EQ(r.at("name"), row.scenario.name);
    EXPECT_EQ(r.at("fault"), fault_kind_name(row.scenario.kind));
    EXPECT_EQ(r.at("pass"), false);
  }
}

// Names with quotes, backslashes and control characters, and values that are NaN or infinite,
// still give JSON that parses back: the strings as they were, the non-finite numbers as null.
TEST(FaultMatrixReport, TheJsonParsesBackWithControlCharactersAndNaN) {
  FaultMatrixRow row;
  row.scenario.name = std::string("a\"b\\c\n\t\x01\x1f") + '\0' + "end";
  row.scenario.source = "dir/\x7f\r.yaml";
  row.latency_s = std::numeric_limits<double>::quiet_NaN();
  row.observed.worst_torque_ratio = std::numeric_limits<double>::infinity();
  row.observed.start_s = -std::numeric_limits<double>::infinity();
  row.observed.detected_s = 0.25;
  const std::string text = fault_matrix_json({row});
  for (const char c : text) EXPECT_FALSE(c >= 0 && c < 0x20 && c != '\n') << int(c);
  const nlohmann::json json = nlohmann::json::parse(text);
  const nlohmann::json& r = json.at("scenarios").at(0);
  EXPECT_EQ(r.at("name").get<std::string>(), row.scenario.name);
  EXPECT_EQ(r.at("source").get<std::string>(), row.scenario.source);
  EXPECT_TRUE(r.at("latency_s").is_null());
  EXPECT_TRUE(r.at("worst_torque_ratio").is_null());
  EXPECT_TRUE(r.at("start_s").is_null());
  EXPECT_EQ(r.at("detected_s"), 0.25);
}

}  // namespace
}  // namespace icub::hil
