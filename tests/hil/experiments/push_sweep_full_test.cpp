// The full push sweep (hil/experiments/push_sweep_command.hpp): every stance, the eight
// directions, every step time and the adaptive one, pushes in 0.5 N s steps and a bisection to
// 0.1 N s, one thread per core (168 cells, a few minutes). Label sweep: not in `ctest --preset
// release`; run it with `ctest --preset sweep`. Checks every row as the smoke sweep does
// (push_sweep_checks.hpp) and writes the table and the CSV beside the test binary
// (push_sweep_full.txt, push_sweep_full.csv), the figures of docs/results.md.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "hil/experiments/push_sweep_command.hpp"
#include "tests/hil/experiments/push_sweep_checks.hpp"
#include "tests/tools/temp_dir.hpp"

namespace icub::hil {
namespace {

TEST(PushSweepFull, EveryStanceDirectionAndStepTime) {
  PushSweepOptions o;
  o.stances = {"all"};
  o.directions = {"all"};
  o.step_times = {"0.3", "0.4", "0.5", "0.55", "0.6", "adaptive"};
  o.csv_path = std::string(ICUB_SWEEP_OUT_DIR) + "/push_sweep_full.csv";
  o.short_progress = true;
  std::ostringstream out;
  ASSERT_EQ(push_sweep_command(o, out, std::cerr), 0);
  std::ofstream(std::string(ICUB_SWEEP_OUT_DIR) + "/push_sweep_full.txt") << out.str();
  std::printf("%s", out.str().c_str());
  const std::vector<sweep_checks::SweepRow> rows =
      sweep_checks::sweep_rows(testing::read_file(o.csv_path));
  ASSERT_EQ(rows.size(), 3u * 8u * 7u);
  EXPECT_EQ(sweep_checks::expect_sane_sweep(rows), 3 * 8 * 6);
}

}  // namespace
}  // namespace icub::hil
