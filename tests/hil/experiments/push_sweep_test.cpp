// `icub-sil push-sweep` through its library function (hil/experiments/push_sweep_command.hpp): a
// tiny sweep (lateral and forward, T 0.5 s, bisection to 2 N s: four cells) serial and on two
// threads gives the same table and a byte-identical CSV, with sane limits; the progress lines;
// option errors naming the option, before any simulation.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "hil/experiments/push_sweep_command.hpp"
#include "tests/tools/temp_dir.hpp"

namespace icub::hil {
namespace {

namespace fs = std::filesystem;

using testing::read_file;
using testing::TempDir;

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::istringstream in(text);
  for (std::string p; std::getline(in, p, sep);) parts.push_back(p);
  return parts;
}

// The table without its last line (the CSV's path).
std::string table_of(const std::string& out) { return out.substr(0, out.find("  CSV: ")); }

struct Row {
  std::string direction;
  int stepping = -1;
  double step_time_s = NAN;
  double recovered_Ns = NAN, failed_Ns = NAN;
  double j0_Ns = NAN, j1_Ns = NAN, j2_Ns = NAN;
  std::string stance;
  int adaptive = -1;
  int steps = -1;
};

std::vector<Row> rows_of(const std::string& csv) {
  const std::vector<std::string> lines = split(csv, '\n');
  EXPECT_EQ(lines.at(0),
            "direction,dx,dy,step_time_s,stepping,largest_recovered_Ns,first_failed_Ns,j0_Ns,"
            "j1_Ns,trials,stance,adaptive,j2_Ns,steps");
  std::vector<Row> rows;
  auto number = [](const std::string& s) { return std::strtod(s.c_str(), nullptr); };
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = split(lines[i], ',');
    EXPECT_EQ(f.size(), 14u) << lines[i];
    if (f.size() != 14u) continue;
    rows.push_back({f[0], std::stoi(f[4]), number(f[3]), number(f[5]), number(f[6]), number(f[7]),
                    number(f[8]), number(f[12]), f[10], std::stoi(f[11]), std::stoi(f[13])});
  }
  return rows;
}

PushSweepOptions tiny_sweep() {
  PushSweepOptions o;
  o.directions = {"lateral", "forward"};
  o.step_times = {"0.5"};
  o.resolution_Ns = 2.0;  // 6 trials a cell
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
}

}  // namespace
}  // namespace icub::hil
