// The push sweep's CSV (hil/experiments/push_sweep_command.hpp) read back, and what every sweep
// must show, for the smoke sweep (push_sweep_test.cpp) and the full one (push_sweep_full_test.cpp):
// balancing alone recovers something everywhere; forward, stepping recovers at least what
// balancing alone does and J0 < J1 <= J2; sideways from two feet J1 = J0 (no step gains there);
// a cell where stepping recovered more than balancing alone took a step.
#pragma once

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace icub::hil::sweep_checks {

inline std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::istringstream in(text);
  for (std::string p; std::getline(in, p, sep);) parts.push_back(p);
  return parts;
}

struct SweepRow {
  std::string direction;
  int stepping = -1;
  double step_time_s = NAN;
  double recovered_Ns = NAN, failed_Ns = NAN;
  double j0_Ns = NAN, j1_Ns = NAN, j2_Ns = NAN;
  std::string stance;
  int adaptive = -1;
  int steps = -1;
};

inline std::vector<SweepRow> sweep_rows(const std::string& csv) {
  const std::vector<std::string> lines = split(csv, '\n');
  EXPECT_EQ(lines.at(0),
            "direction,dx,dy,step_time_s,stepping,largest_recovered_Ns,first_failed_Ns,j0_Ns,"
            "j1_Ns,trials,stance,adaptive,j2_Ns,steps");
  std::vector<SweepRow> rows;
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

// The checks above on every row; returns the number of stepping rows checked.
inline int expect_sane_sweep(const std::vector<SweepRow>& rows) {
  int checked = 0;
  const SweepRow* off = nullptr;  // the stepping-off row of the stance and direction
  for (const SweepRow& r : rows) {
    const std::string cell = r.stance + " " + r.direction + " T " + std::to_string(r.step_time_s) +
                             (r.adaptive == 1 ? " adaptive" : "") +
                             (r.stepping == 1 ? " stepping" : " balancing alone");
    if (r.stepping == 0) {
      off = &r;
      EXPECT_GT(r.recovered_Ns, 0.0) << cell;
      EXPECT_EQ(r.steps, 0) << cell;
      continue;
    }
    if (off == nullptr || off->stance != r.stance || off->direction != r.direction) {
      ADD_FAILURE() << cell << ": no stepping-off row before it";
      continue;
    }
    ++checked;
    EXPECT_GT(r.j0_Ns, 0.0) << cell;
    EXPECT_DOUBLE_EQ(r.j0_Ns, off->j0_Ns) << cell;
    EXPECT_LE(r.j0_Ns, r.j1_Ns) << cell;
    EXPECT_LE(r.j1_Ns, r.j2_Ns) << cell;
    if (r.recovered_Ns > off->recovered_Ns) {
      EXPECT_GE(r.steps, 1) << cell;
    }
    if (r.direction == "forward") {
      EXPECT_GE(r.recovered_Ns, off->recovered_Ns) << cell;
      EXPECT_LT(r.j0_Ns, r.j1_Ns) << cell;
    }
    if (r.direction == "lateral" && r.stance == "two-feet") {
      EXPECT_EQ(r.j1_Ns, r.j0_Ns) << cell;
      EXPECT_EQ(r.j2_Ns, r.j0_Ns) << cell;
    }
  }
  return checked;
}

}  // namespace icub::hil::sweep_checks
