// `icub-sil balance` through its library functions (hil/experiments/balance_command.hpp): a
// one-foot hold with a push of half the balancing bound, the CSV's columns and rows, determinism,
// the exit status of a fall, option and file errors naming the culprit, and the plot.
#include "hil/experiments/balance_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "hil/experiments/recovery.hpp"
#include "model/model.hpp"
#include "tests/tools/temp_dir.hpp"

namespace icub::hil {
namespace {

namespace fs = std::filesystem;
using control::Phase;

using testing::read_file;
using testing::TempDir;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// On two feet, a push of 0.5 J0 at 0.5 s, 1 s in all: short enough to run several times.
BalanceOptions short_two_feet_run() {
  BalanceOptions o;
  o.duration_s = 1.0;
  o.one_foot_at_s = -1.0;
  o.push_j0_fraction = 0.5;
  o.push_at_s = 0.5;
  o.progress = false;
  return o;
}

TEST(BalanceCommand, HoldsOneFootAndRejectsHalfTheBalancingBoundPush) {
  // One-foot balance is reached at about 4.3 s; the push starts 0.7 s later and is judged 3 s
  // after its end (recovered: standing then).
  BalanceOptions o;
  o.duration_s = 8.2;
  o.one_foot_at_s = 0.3;
  o.push_j0_fraction = 0.5;
  o.push_at_s = 5.0;
  o.every = 10;
  o.progress = false;
  std::ostringstream csv;
  const BalanceSummary s = run_balance(o, &csv, nullptr);
  std::printf("%s", format_balance_summary(s).c_str());

  EXPECT_NEAR(s.simulated_s, 8.2, 1e-9);
  EXPECT_FALSE(s.duration_extended);
  // The set-up sequence, all of it; the push is too small for a step.
  for (int p = 0; p <= static_cast<int>(Phase::kOneFootBalance); ++p) {
    EXPECT_GE(s.phase_entered_s[p], 0.0) << control::phase_name(static_cast<Phase>(p));
  }
  EXPECT_LT(s.phase_entered_s[static_cast<int>(Phase::kStep)], 0.0);
  EXPECT_LT(s.phase_entered_s[static_cast<int>(Phase::kSafeStop)], 0.0);
  EXPECT_LT(s.phase_entered_s[static_cast<int>(Phase::kOneFootBalance)], 5.0);
  EXPECT_TRUE(s.one_foot_held);
  EXPECT_EQ(s.final_phase, Phase::kOneFootBalance);
  EXPECT_EQ(s.faults, 0u);
  EXPECT_FALSE(s.fall.fallen);
  EXPECT_GE(s.min_right_clearance_m, 0.02);
  EXPECT_GT(s.single_support_ticks, 0);
  EXPECT_GT(s.min_icp_margin_single_m, 0.0);
  EXPECT_GT(s.min_icp_margin_double_m, 0.0);
  EXPECT_LT(s.max_torque_step_Nm, 2.0);
  // J0 = m w0 r_max with z0 the CoM height at start (about 0.56 m) and r_max = 0.02 m.
  const double m = model::icub_model().total_mass_kg;
  EXPECT_NEAR(s.j0_Ns, m * std::sqrt(9.81 / 0.56) * 0.02, 0.05);
  EXPECT_NEAR(s.push_impulse_Ns, 0.5 * s.j0_Ns, 1e-12);
  EXPECT_TRUE(s.push_applied);
  EXPECT_TRUE(s.push_judged);
  EXPECT_TRUE(s.push_rejected) << recovery_failure_names(s.push_failures);
  EXPECT_NEAR(s.push_judged_at_s, 5.1 + 3.0, 1e-6);
  EXPECT_TRUE(s.push_standing.standing) << sim::describe_standing(s.push_standing);
  EXPECT_EQ(s.push_standing.support, sim::StandingSupport::kLeftFoot);
  EXPECT_LT(s.push_settle_speed_mps, 0.005);
  EXPECT_TRUE(s.standing_at_end.standing) << sim::describe_standing(s.standing_at_end);

  // The CSV: the documented header, one row every 10 ticks from t = 2 ms (the loop's first
  // period is the start-up posture hold) to 8.2 s.
  const std::vector<std::string> lines = lines_of(csv.str());
  ASSERT_FALSE(lines.empty());
  const std::string& header = lines[0];
  EXPECT_EQ(header.rfind("time_s,phase,faults,com_x_m,com_y_m,com_z_m,com_est_x_m,", 0), 0u)
      << header;
  for (const char* col :
       {"com_ref_y_m", "icp_y_m", "icp_est_y_m", "cop_est_y_m", "cop_qp_y_m", "l_fn_est_N",
        "r_fn_est_N", "r_clearance_m", "max_abs_tau_Nm", "tau_cmd_r_ankle_roll_Nm"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  EXPECT_EQ(columns, 31 + model::kNumJoints);
  EXPECT_EQ(static_cast<std::int64_t>(lines.size()) - 1, s.rows);
  EXPECT_EQ(s.rows, 819);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    ASSERT_EQ(std::count(lines[i].begin(), lines[i].end(), ',') + 1, columns) << "row " << i;
  }
}

TEST(BalanceCommand, SameSeedSameCsvBytes) {
  BalanceOptions o = short_two_feet_run();
  o.precision = 17;
  o.seed = 7;
  std::ostringstream a, b, c;
  const BalanceSummary sa = run_balance(o, &a, nullptr);
  run_balance(o, &b, nullptr);
  o.seed = 8;
  run_balance(o, &c, nullptr);
  EXPECT_EQ(sa.rows, 999);
  EXPECT_TRUE(sa.push_applied);
  EXPECT_EQ(a.str(), b.str());
  EXPECT_NE(a.str(), c.str()) << "the seed drives the sensor noise";
}

TEST(BalanceCommand, WritesTheCsvFileAndTheSummary) {
  TempDir dir("icub_balance");
  BalanceOptions o = short_two_feet_run();
  o.csv_path = dir.file("run.csv");
  std::ostringstream out, err;
  ASSERT_EQ(balance_command(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("phases reached: startup"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("one-foot balance: not requested"), std::string::npos);
  EXPECT_NE(out.str().find("push: 1.38"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("not judged"), std::string::npos) << "1 s runs end before 3.6 s";
  EXPECT_NE(out.str().find("at the end: not standing: "), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("watched too short"), std::string::npos)
      << "a second of CoM speed is needed: " << out.str();
  EXPECT_NE(out.str().find("CSV: " + o.csv_path + " (999 rows)"), std::string::npos);
  EXPECT_EQ(lines_of(read_file(o.csv_path)).size(), 1000u);
}

TEST(BalanceCommand, AFallExitsWithOneAndSaysSo) {
  BalanceOptions o = short_two_feet_run();
  o.duration_s = 3.0;
  o.push_j0_fraction = 0.0;
  o.push_impulse_Ns = 20.0;  // 7 J0: beyond any balancing without a step
  std::ostringstream out, err;
  EXPECT_EQ(balance_command(o, out, err), 1);
  EXPECT_NE(out.str().find("FAILED: the robot fell"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("push rejected: NO"), std::string::npos) << out.str();
}

TEST(BalanceCommand, BadOptionsAndFilesAreNamed) {
  TempDir dir("icub_balance");
  struct Case {
    const char* what;
    void (*edit)(BalanceOptions&);
  };
  const Case cases[] = {
      {"--duration", [](BalanceOptions& o) { o.duration_s = -1.0; }},
      {"--every", [](BalanceOptions& o) { o.every = 0; }},
      {"--precision", [](BalanceOptions& o) { o.precision = 18; }},
      {"--push-impulse", [](BalanceOptions& o) { o.push_impulse_Ns = -1.0; }},
      {"--push-j0", [](BalanceOptions& o) { o.push_j0_fraction = -0.5; }},
      {"--push-impulse and --push-j0", [](BalanceOptions& o) { o.push_impulse_Ns = 1.0; }},
      {"--push-direction",
       [](BalanceOptions& o) {
         o.push_direction_xy = {0.0, 0.0};
       }},
      {"/no/such/dir/run.csv", [](BalanceOptions& o) { o.csv_path = "/no/such/dir/run.csv"; }},
      {"/no/such/dir/run.png", [](BalanceOptions& o) { o.plot_path = "/no/such/dir/run.png"; }},
  };
  for (const Case& c : cases) {
    BalanceOptions o = short_two_feet_run();
    c.edit(o);
    std::ostringstream out, err;
    EXPECT_EQ(balance_command(o, out, err), 2) << c.what;
    EXPECT_NE(err.str().find(c.what), std::string::npos) << c.what << ": " << err.str();
    EXPECT_TRUE(out.str().empty()) << c.what << ": nothing runs";
  }
}

TEST(BalanceCommand, PlotsAPng) {
  TempDir dir("icub_balance");
  BalanceOptions o = short_two_feet_run();
  o.plot_path = dir.file("run.png");  // no --csv: the command uses a temporary one
  std::ostringstream out, err;
  ASSERT_EQ(balance_command(o, out, err), 0) << err.str();
  if (out.str().find("plot: skipped") != std::string::npos) {
    GTEST_SKIP() << "no python3 with matplotlib: " << err.str();
  }
  EXPECT_NE(out.str().find("plot: " + o.plot_path), std::string::npos) << out.str();
  ASSERT_TRUE(fs::exists(o.plot_path));
  EXPECT_GT(fs::file_size(o.plot_path), 1000u);
  EXPECT_EQ(read_file(o.plot_path).substr(1, 3), "PNG");
}

}  // namespace
}  // namespace icub::hil
