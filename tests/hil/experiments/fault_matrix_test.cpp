// The fault matrix (hil/experiments/fault_matrix.hpp, docs/FAULTS.md): every shipped scenario of
// hil/experiments/faults/ injected into the paper's push experiment over CAN in lockstep. Per
// scenario: every fault started and was detected within its documented bound (where it has one),
// the documented reaction (ride through, degrade, or a safe stop within the ride-through allowance
// of the detection), no non-finite or over-limit torque ever commanded, the push recovered where
// the scenario requires it, the row judged judge_after_s past the latest of its onsets, its safe
// stop and its push's end (or 0.5 s after a fall), and the outcome the design expects: standing,
// crane (a fall expected), or not capturable. The capturability model on made-up states; the
// table and the JSON have a row per scenario.
#include "hil/experiments/fault_matrix.hpp"

#include <algorithm>
#include <cmath>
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
  static void SetUpTestSuite() { anchors_ = fault_free_anchors(PushExperiment{}); }
  static FaultAnchors anchors_;
};
FaultAnchors FaultMatrix::anchors_;

TEST_P(FaultMatrix, DetectedReactedBoundedRecoveredAndJudgedAfterTheStop) {
  const FaultScenario s = load_fault_scenario(GetParam());
  const FaultMatrixRow r = run_fault_scenario(s, PushExperiment{}, anchors_);
  std::printf("%s", format_fault_matrix({r}).c_str());
  ASSERT_EQ(r.observed_all.size(), fault_count(s));
  for (const FaultObservation& o : r.observed_all) EXPECT_GE(o.start_s, 0.0);
  EXPECT_TRUE(r.detected_ok) << r.why;
  EXPECT_TRUE(r.reaction_ok) << r.why;
  EXPECT_TRUE(r.torques_ok) << r.why;
  for (const FaultObservation& o : r.observed_all) EXPECT_LE(o.worst_torque_ratio, 1.0);
  EXPECT_TRUE(r.recovery_ok) << r.why;
  EXPECT_TRUE(r.outcome_ok) << r.why;
  for (std::size_t k = 0; k < fault_count(s); ++k) {
    const FaultScenario f = single_fault(s, k);
    const bool random_corruption =
        f.kind == FaultKind::kCorruptPayload || f.kind == FaultKind::kWrongDlc;
    if (f.expect.detection_bound_s >= 0.0 && !random_corruption) {
      EXPECT_GE(r.latency_all_s[k], 0.0) << k;
      EXPECT_LE(r.latency_all_s[k], f.expect.detection_bound_s + 1e-9) << k;
    }
    if (random_corruption) {
      EXPECT_TRUE(r.observed_all[k].detections_in_the_hit_period) << k;
    }
  }
  if (s.expect.reaction == FaultReaction::kSafeStop) {
    EXPECT_GE(r.observed.safe_stop_s, 0.0);
    EXPECT_FALSE(r.push_recovered);
  } else {
    EXPECT_LT(r.observed.safe_stop_s, 0.0);
  }
  // The judgement's time: judge_after_s past the latest event, or 0.5 s after a fall.
  double latest = r.push.push_applied ? r.push.push_end_s : 0.0;
  for (const FaultObservation& o : r.observed_all) latest = std::max(latest, o.start_s);
  latest = std::max(latest, r.push.safe_stop_s);
  if (r.push.fall.fallen) {
    EXPECT_NEAR(r.judged_at_s, r.push.fall_time_s + 0.5, 2e-3);
  } else {
    EXPECT_NEAR(r.judged_at_s, latest + s.expect.judge_after_s, 2e-3);
  }
  EXPECT_TRUE(r.capture.valid);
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

// The capturability model on made-up states: the left foot at the origin, omega0 4.2 1/s, 33 kg.
SupportState one_foot(const Eigen::Vector2d& icp) {
  SupportState s;
  s.t_s = 1.0;
  s.icp_W = icp;
  s.omega0 = 4.2;
  s.mass_kg = 33.0;
  s.touching = {true, false};
  s.soles[0] = control::PlanarPose{Eigen::Vector2d::Zero(), 0.0};
  s.soles[1] = control::PlanarPose{Eigen::Vector2d(0.0, -0.14), 0.0};
  for (std::size_t f = 0; f < 2; ++f) {
    const model::FootRectangle& b = model::kFootBox[f];
    for (int q = 0; q < 4; ++q) {
      s.box[f][static_cast<std::size_t>(q)] =
          s.soles[f].to_world({(q & 1) ? b.x_max : b.x_min, (q & 2) ? b.y_max : b.y_min});
    }
  }
  return s;
}

TEST(Capturability, TheRectangleTheFeetAndOneStep) {
  const control::ControllerConfig c;  // CoP rectangle y +-0.02 m, steps of 0.3 m in 0.55 s
  const Eigen::Vector2d none = Eigen::Vector2d::Zero(), right(0.0, -1.0);
  // Inside the CoP rectangle: capturable by balancing alone, by its margin.
  CaptureBound b = capture_bound(one_foot({0.0, -0.01}), CaptureStrategy::kBalance, c, 0.0, none);
  EXPECT_TRUE(b.capturable);
  EXPECT_NEAR(b.outside_m, -0.01, 1e-9);
  // 1 cm beyond the rectangle: balancing alone misses it, one step of 0.3 m within 0.55 s takes
  // back 0.3 e^{-2.31} = 29.7 mm of excess.
  b = capture_bound(one_foot({0.03, -0.03}), CaptureStrategy::kBalance, c, 0.0, none);
  EXPECT_FALSE(b.capturable);
  EXPECT_NEAR(b.outside_m, 0.01, 1e-9);
  EXPECT_NEAR(b.outside_Ns, 33.0 * 4.2 * 0.01, 1e-9);
  b = capture_bound(one_foot({0.03, -0.03}), CaptureStrategy::kStep, c, 0.0, none);
  EXPECT_TRUE(b.capturable);
  const double reach = 0.3 * std::exp(-4.2 * 0.55);
  EXPECT_NEAR(b.outside_m, 0.01 - reach, 1e-9);
  // 5 cm beyond: beyond one step too; a step half done reaches further.
  b = capture_bound(one_foot({0.03, -0.07}), CaptureStrategy::kStep, c, 0.0, none);
  EXPECT_FALSE(b.capturable);
  EXPECT_NEAR(b.outside_m, 0.05 - reach, 1e-9);
  SupportState swing = one_foot({0.03, -0.07});
  swing.stepping = true;
  swing.step_elapsed_s = 0.3;
  b = capture_bound(swing, CaptureStrategy::kBalance, c, 0.0, none);  // the step under way lands
  EXPECT_NEAR(b.outside_m, 0.05 - 0.3 * std::exp(-4.2 * 0.25), 1e-9);
  EXPECT_TRUE(b.capturable);
  // The hold: no step, but the whole foot (y down to -0.031 m).
  b = capture_bound(one_foot({0.03, -0.025}), CaptureStrategy::kHold, c, 0.0, none);
  EXPECT_TRUE(b.capturable);
  EXPECT_NEAR(b.outside_m, -0.006, 1e-9);
  b = capture_bound(one_foot({0.03, -0.04}), CaptureStrategy::kHold, c, 0.0, none);
  EXPECT_FALSE(b.capturable);
  EXPECT_NEAR(b.outside_m, 0.009, 1e-9);
  // A push under way: its impulse still to come moves the ICP by J / (m omega0).
  b = capture_bound(one_foot({0.03, -0.01}), CaptureStrategy::kHold, c, 33.0 * 4.2 * 0.03, right);
  EXPECT_NEAR(b.outside_m, 0.009, 1e-9);
  // Both feet held: the hull of the two boxes.
  SupportState two = one_foot({0.03, -0.07});
  two.touching = {true, true};
  b = capture_bound(two, CaptureStrategy::kHold, c, 0.0, none);
  EXPECT_TRUE(b.capturable);
  // No foot on the ground.
  SupportState air = two;
  air.touching = {false, false};
  EXPECT_FALSE(capture_bound(air, CaptureStrategy::kHold, c, 0.0, none).capturable);
  // A push still to come, against J0 (no step) or J1 (one step).
  b = push_capture_bound(4.97, 2.76, 6.93, CaptureStrategy::kBalance, 33.0, 4.2, 5.0);
  EXPECT_FALSE(b.capturable);
  EXPECT_NEAR(b.outside_Ns, 2.21, 1e-9);
  EXPECT_NEAR(b.outside_m, 2.21 / (33.0 * 4.2), 1e-9);
  EXPECT_TRUE(push_capture_bound(4.97, 2.76, 6.93, CaptureStrategy::kStep, 33, 4.2, 5).capturable);
}

TEST(FaultMatrixReport, EveryShippedFaultKindHasARowInTheTableAndTheJson) {
  const std::vector<std::string> paths = shipped_fault_scenarios();
  ASSERT_GE(paths.size(), 38u);
  std::vector<bool> kinds(kNumFaultKinds, false);
  int several = 0;
  for (const std::string& p : paths) {
    const FaultScenario s = load_fault_scenario(p);
    kinds[static_cast<int>(s.kind)] = true;
    several += fault_count(s) > 1;
  }
  for (int k = 0; k < kNumFaultKinds; ++k) {
    EXPECT_TRUE(kinds[k]) << fault_kind_name(static_cast<FaultKind>(k));
  }
  EXPECT_GE(several, 4) << "scenarios with two faults at once";
  // The report's shape, on one short scenario.
  FaultMatrixRow row;
  row.scenario = load_fault_scenario(paths.front());
  const std::string table = format_fault_matrix({row, row});
  EXPECT_NE(table.find("fault matrix: 0 of 2 scenarios pass"), std::string::npos) << table;
  EXPECT_NE(table.find("exp. outcome"), std::string::npos) << table;
  const nlohmann::json json = nlohmann::json::parse(fault_matrix_json({row, row}));
  ASSERT_EQ(json.at("scenarios").size(), 2u);
  for (const nlohmann::json& r : json.at("scenarios")) {
    EXPECT_EQ(r.at("name"), row.scenario.name);
    EXPECT_EQ(r.at("fault"), fault_kind_name(row.scenario.kind));
    EXPECT_EQ(r.at("pass"), false);
    EXPECT_EQ(r.at("expected_outcome"), fault_outcome_name(row.scenario.expect.outcome));
    for (const char* key : {"outcome", "outcome_s", "judged_at_s", "capture", "faults"}) {
      EXPECT_TRUE(r.contains(key)) << key;
    }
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
  row.capture.outside_m = std::numeric_limits<double>::infinity();
  const std::string text = fault_matrix_json({row});
  for (const char c : text) EXPECT_FALSE(c >= 0 && c < 0x20 && c != '\n') << int(c);
  const nlohmann::json json = nlohmann::json::parse(text);
  const nlohmann::json& r = json.at("scenarios").at(0);
  EXPECT_EQ(r.at("name").get<std::string>(), row.scenario.name);
  EXPECT_EQ(r.at("source").get<std::string>(), row.scenario.source);
  EXPECT_TRUE(r.at("latency_s").is_null());
  EXPECT_TRUE(r.at("worst_torque_ratio").is_null());
  EXPECT_TRUE(r.at("start_s").is_null());
  EXPECT_TRUE(r.at("capture").at("outside_m").is_null());
  EXPECT_EQ(r.at("detected_s"), 0.25);
}

}  // namespace
}  // namespace icub::hil
