// The fault matrix (hil/experiments/fault_matrix.hpp, docs/FAULTS.md): every shipped scenario of hil/experiments/faults/
// injected into the paper's push experiment over CAN in lockstep. Per fault: detected within its
// documented bound (where it has one), the documented reaction (ride through, degrade, or a safe
// stop within the ride-through allowance of the detection), no non-finite or over-limit torque
// ever commanded, and the push recovered where the scenario requires it (1% random loss among
// them). The table and the JSON have a row per scenario.
#include "hil/experiments/fault_matrix.hpp"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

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
  const std::string json = fault_matrix_json({row, row});
  EXPECT_NE(json.find("\"name\": \"" + row.scenario.name + "\""), std::string::npos);
  EXPECT_NE(json.find("},\n"), std::string::npos);
}

}  // namespace
}  // namespace icub::hil
