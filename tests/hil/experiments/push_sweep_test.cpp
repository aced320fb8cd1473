// `icub-sil push-sweep` through its library function (hil/experiments/push_sweep_command.hpp): a
// tiny sweep (lateral and forward, T 0.5 s, in 2 N s steps: four cells) serial and on two
// threads gives the same table and a byte-identical CSV, with sane limits; the progress lines;
// a smoke sweep of the other stances and the adaptive step time (lateral and forward, from the
// right foot and two feet, T 0.3 s and adaptive, in 1 N s steps: twelve cells) with the
// checks of push_sweep_checks.hpp; option errors naming the option, before any simulation. The
// full sweep (every stance, direction and step time) is push_sweep_full_test.cpp, label sweep.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "hil/experiments/push_sweep_command.hpp"
#include "tests/hil/experiments/push_sweep_checks.hpp"
#include "tests/tools/temp_dir.hpp"

namespace icub::hil {
namespace {

namespace fs = std::filesystem;

using testing::read_file;
using testing::TempDir;

// The table without its last line (the CSV's path).
std::string table_of(const std::string& out) { return out.substr(0, out.find("  CSV: ")); }

using Row = sweep_checks::SweepRow;

std::vector<Row> rows_of(const std::string& csv) { return sweep_checks::sweep_rows(csv); }

PushSweepOptions tiny_sweep() {
  PushSweepOptions o;
  o.directions = {"lateral", "forward"};
  o.step_times = {"0.5"};
  o.resolution_Ns = 2.0;  // the scan in 2 N s steps
  return o;
}

TEST(PushSweep, TwoThreadsGiveTheSerialFilesWithSaneLimits) {
  TempDir dir("icub_push_sweep");
  PushSweepOptions serial = tiny_sweep();
  serial.jobs = 1;
  serial.progress = false;
  serial.csv_path = dir.file("serial.csv");
  PushSweepOptions pooled = tiny_sweep();
  pooled.jobs = 2;
  pooled.csv_path = dir.file("pooled.csv");
  std::ostringstream out1, err1, out2, err2;
  ASSERT_EQ(push_sweep_command(serial, out1, err1), 0) << err1.str();
  ASSERT_EQ(push_sweep_command(pooled, out2, err2), 0) << err2.str();

  const std::string csv = read_file(serial.csv_path);
  EXPECT_EQ(read_file(pooled.csv_path), csv);
  EXPECT_EQ(table_of(out2.str()), table_of(out1.str()));

  const std::vector<Row> rows = rows_of(csv);
  ASSERT_EQ(rows.size(), 4u) << csv;
  const char* order[][2] = {{"lateral", "0"}, {"lateral", "1"}, {"forward", "0"}, {"forward", "1"}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    EXPECT_EQ(r.direction, order[i][0]);
    EXPECT_EQ(r.stepping, std::stoi(order[i][1]));
    EXPECT_GT(r.recovered_Ns, 0.0) << r.direction << " stepping " << r.stepping;
    EXPECT_GT(r.failed_Ns, r.recovered_Ns) << r.direction << " stepping " << r.stepping;
  }
  EXPECT_GE(rows[1].recovered_Ns, rows[0].recovered_Ns);  // lateral: a step adds to balancing

  // Progress: none when off; on, a line per cell, the last one counting them all.
  EXPECT_EQ(err1.str(), "");
  const std::string e = err2.str();
  EXPECT_NE(e.find("[push-sweep] set-up done: 4 cells on 2 threads"), std::string::npos) << e;
  for (const char* k : {"cell 1/4 done: ", "cell 2/4 done: ", "cell 3/4 done: ", "cell 4/4 done: "})
    EXPECT_NE(e.find(k), std::string::npos) << k << " in\n" << e;
  EXPECT_NE(e.find("lateral, stepping on, T 0.50 s: "), std::string::npos) << e;
}

TEST(PushSweep, TheOtherStancesAndTheAdaptiveStepTime) {
  TempDir dir("icub_push_sweep_smoke");
  PushSweepOptions o;
  o.stances = {"right", "two-feet"};
  o.directions = {"lateral", "forward"};
  o.step_times = {"0.3", "adaptive"};
  o.resolution_Ns = 1.0;  // the scan in 1 N s steps
  o.jobs = 2;
  o.progress = false;
  o.csv_path = dir.file("smoke.csv");
  std::ostringstream out, err;
  ASSERT_EQ(push_sweep_command(o, out, err), 0) << err.str();
  std::printf("%s", out.str().c_str());
  const std::vector<Row> rows = rows_of(read_file(o.csv_path));
  ASSERT_EQ(rows.size(), 12u);
  EXPECT_EQ(sweep_checks::expect_sane_sweep(rows), 8);
  const char* stance[] = {"right",    "right",    "right",    "right",    "right",    "right",
                          "two-feet", "two-feet", "two-feet", "two-feet", "two-feet", "two-feet"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].stance, stance[i]) << i;
    EXPECT_EQ(rows[i].adaptive, i % 3 == 2 ? 1 : 0) << i;
  }
  EXPECT_DOUBLE_EQ(rows[2].step_time_s, 0.55);  // the adaptive cell's nominal
  // From the right foot, lateral is toward the left foot (+y), and a step recovers more than
  // balancing alone there, as forward from two feet.
  EXPECT_GT(rows[1].recovered_Ns, rows[0].recovered_Ns);
  EXPECT_GT(rows[10].recovered_Ns, rows[9].recovered_Ns);
  EXPECT_GE(rows[10].steps, 1);
  const std::string table = out.str();
  EXPECT_NE(table.find("stance    direction  T (s)"), std::string::npos) << table;
  EXPECT_NE(table.find("two-feet  lateral    adapt"), std::string::npos) << table;
  // A crossing step's reach for the one-foot stance only.
  EXPECT_NE(table.find("\nright: crossing reach -0.1"), std::string::npos) << table;
  EXPECT_EQ(table.find("left: crossing reach"), std::string::npos) << table;
  EXPECT_EQ(table.find("two-feet: crossing reach"), std::string::npos) << table;
  const std::string csv = read_file(o.csv_path);
  EXPECT_NE(csv.find("\nlateral,0.000000,1.000000,0.300,1,"), std::string::npos) << csv;
}

TEST(PushSweep, OptionErrorsNameTheOption) {
  struct Case {
    const char* option;
    PushSweepOptions o;
  };
  std::vector<Case> cases;
  PushSweepOptions o;
  o.step_times = {"0.3", "0.4", "0.5", "0.55", "0.6", "0.5"};
  cases.push_back({"--step-times", o});
  o = {};
  o.step_times = {"0.1"};
  cases.push_back({"--step-times", o});
  o = {};
  o.step_times = {"adaptive", "0.3", "adaptive"};
  cases.push_back({"--step-times", o});
  o = {};
  o.step_times = {"fast"};
  cases.push_back({"--step-times", o});
  o = {};
  o.stances = {"all", "left"};
  cases.push_back({"--stance", o});
  o = {};
  o.stances = {"one-foot"};
  cases.push_back({"--stance", o});
  o = {};
  o.directions = {"all", "inward"};
  cases.push_back({"--directions", o});
  o = {};
  o.directions = {"sideways"};
  cases.push_back({"--directions", o});
  o = {};
  o.jobs = -1;
  cases.push_back({"--jobs", o});
  o = {};
  o.resolution_Ns = 0.0;
  cases.push_back({"--resolution", o});
  for (Case& c : cases) {
    c.o.csv_path = "/nonexistent-dir/sweep.csv";  // were the options accepted: refused next
    std::ostringstream out, err;
    EXPECT_EQ(push_sweep_command(c.o, out, err), 2) << c.option;
    EXPECT_NE(err.str().find(c.option), std::string::npos) << err.str();
    EXPECT_EQ(out.str(), "") << c.option;
  }
}

TEST(PushSweep, TheEightDirections) {
  const std::vector<std::string> names = push_sweep_direction_names();
  ASSERT_EQ(names.size(), 8u);
  EXPECT_EQ(names[0], "lateral");
  EXPECT_EQ(names[3], "diagonal");
  EXPECT_EQ(names[4], "inward");
  EXPECT_EQ(push_sweep_stance_names(), (std::vector<std::string>{"left", "right", "two-feet"}));
}

}  // namespace
}  // namespace icub::hil
