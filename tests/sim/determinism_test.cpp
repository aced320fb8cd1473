// Determinism: the same scenario run twice gives bit-identical logs. The log is the
// CSV of `icub-sil sim` at 17 significant digits (every double round-trips), written by the
// command's own code path (hil::run_scenario) twice in one process, and by the executable in two
// separate processes; all three must be the same bytes. The scenario has a push and sensor noise,
// so the push schedule and the seeded noise streams are covered too; a different seed must change
// the log (the comparison can see a difference).
//
// Built twice (tests/sim/scenario_tests.cmake): determinism_test (label unit, also under ASan)
// runs the in-process comparison for 0.3 s with the push moved to 0.1 s; determinism_long_test
// (ICUB_DETERMINISM_LONG, label sim) runs the shipped scenario for 2.5 s, in process and through
// the executable.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "hil/experiments/sim_command.hpp"
#include "sim/scenario.hpp"

namespace icub::sim {
namespace {

namespace fs = std::filesystem;

#if defined(ICUB_DETERMINISM_LONG)
#define ICUB_DETERMINISM_SUITE DeterminismLong
constexpr double kDuration_s = 2.5;  // the push of push_lateral.yaml starts at 2 s
#else
#define ICUB_DETERMINISM_SUITE Determinism
constexpr double kDuration_s = 0.3;
#endif
constexpr int kPrecision = 17;

const std::string kScenario = std::string(ICUB_SCENARIO_DIR) + "/push_lateral.yaml";

Scenario scenario() {
  Scenario s = load_scenario(kScenario);
#if !defined(ICUB_DETERMINISM_LONG)
  for (ScenarioPush& p : s.pushes) p.push.start_s = 0.1;
#endif
  return s;
}

std::string run_in_process(const Scenario& s) {
  std::ostringstream csv;
  const hil::SimRunSummary summary =
      hil::run_scenario(s, kDuration_s, 1, kPrecision, &csv, nullptr);
  EXPECT_EQ(summary.rows, static_cast<std::int64_t>(std::llround(kDuration_s / s.sim.period_s)));
  return csv.str();
}

TEST(ICUB_DETERMINISM_SUITE, SameScenarioSameBytesInProcess) {
  const Scenario s = scenario();
  const std::string a = run_in_process(s);
  const std::string b = run_in_process(s);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "two runs of " << kScenario << " differ";

  Scenario other = s;
  other.sensors.seed += 1;
  EXPECT_FALSE(run_in_process(other) == a) << "a different sensor seed must change the log";
}

#if defined(ICUB_DETERMINISM_LONG)
std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ICUB_DETERMINISM_SUITE, SameScenarioSameBytesAcrossProcesses) {
  const fs::path dir =
      fs::temp_directory_path() / ("icub_determinism_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string logs[2];
  for (int i = 0; i < 2; ++i) {
    const fs::path csv = dir / ("run" + std::to_string(i) + ".csv");
    const std::string cmd = std::string("'") + ICUB_SIL_PATH + "' sim '" + kScenario +
                            "' --duration " + std::to_string(kDuration_s) + " --precision " +
                            std::to_string(kPrecision) + " --quiet --csv '" + csv.string() +
                            "' > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    logs[i] = read_file(csv);
  }
  fs::remove_all(dir);
  ASSERT_GT(logs[0].size(), 1000u);
  EXPECT_TRUE(logs[0] == logs[1]) << "two processes wrote different logs";
  EXPECT_TRUE(logs[0] == run_in_process(scenario())) << "the executable and the library differ";
}
#endif

}  // namespace
}  // namespace icub::sim
