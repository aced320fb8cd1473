// The real-time runner (hil/runtime/realtime_runner.hpp) on buses where no board answers: the
// start-up fails after its attempts and run() returns with the error naming the board; the
// telemetry has one state row per period and every frame the host sent (26 boards x 3 firmware
// requests); a stop requested before the start sends no torque setpoint. The paced SIL runs (the
// boards in another process) exercise the running path.
#include "hil/runtime/realtime_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/topology.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

struct Fixture {
  firmware_if::Topology topology = firmware_if::default_topology();
  std::vector<std::unique_ptr<firmware_if::VirtualBus>> buses;
  std::vector<std::unique_ptr<firmware_if::VirtualBusPort>> ports;
  std::string dir = "/tmp/icub-runner-test-" + std::to_string(::getpid());
  Fixture() {
    std::system(("mkdir -p " + dir).c_str());
    for (std::size_t b = 0; b < topology.buses.size(); ++b) {
      buses.push_back(std::make_unique<firmware_if::VirtualBus>());
      ports.push_back(std::make_unique<firmware_if::VirtualBusPort>(*buses.back(), "host"));
    }
  }
  ~Fixture() { std::system(("rm -rf " + dir).c_str()); }
  std::vector<std::string> interfaces() const {
    std::vector<std::string> names;
    for (const auto& b : topology.buses) names.push_back(b.interface);
    return names;
  }
};

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

RunnerConfig quiet_config(const Fixture& f) {
  RunnerConfig c;
  c.realtime.lock_memory = false;  // a test process: no locking, no SCHED_FIFO
  c.realtime.priority = 0;
  c.realtime.prefault_stack_bytes = 0;
  c.handle_signals = false;
  c.csv_path = f.dir + "/state.csv";
  c.candump_path = f.dir + "/bus.log";
  return c;
}

TEST(RealtimeRunner, AStartUpWithoutBoardsFailsAndNamesTheBoard) {
  Fixture f;
  RealtimeRunner runner(quiet_config(f), f.interfaces());
  std::vector<firmware_if::CanTransport*> buses;
  for (int b = 0; b < static_cast<int>(f.ports.size()); ++b) {
    buses.push_back(runner.wrap(*f.ports[static_cast<std::size_t>(b)], b));
  }
  ControllerNode node(f.topology, buses, model::icub_model(), control::ControllerConfig{});
  const RunnerReport r = runner.run(node);
  std::ostringstream text;
  print_runner_report(text, r);
  std::printf("%s", text.str().c_str());
  EXPECT_EQ(r.final_state, NodeState::kFailed);
  EXPECT_NE(r.error.find("no reply to GET_FIRMWARE_VERSION after 3 attempts"), std::string::npos)
      << r.error;
  // 3 attempts of 20 ms: the failure comes in the 61st period of the grid, at 60 ms. A period
  // skipped by an overrun (a loaded machine) is counted as missed, not run, and can delay an
  // attempt to the next period run: by at most the missed periods.
  const auto grid_periods = r.periods + r.schedule.missed_periods;
  EXPECT_GE(grid_periods, 61);
  EXPECT_LE(grid_periods, 61 + r.schedule.missed_periods);
  char last_row[32];
  std::snprintf(last_row, sizeof last_row, "%.6f,failed,",
                static_cast<double>(grid_periods - 1) * 1e-3);
  EXPECT_EQ(r.telemetry.states_dropped, 0u);
  EXPECT_EQ(r.telemetry.frames_dropped, 0u);
  const std::vector<std::string> csv = lines_of(f.dir + "/state.csv");
  ASSERT_EQ(csv.size(), static_cast<std::size_t>(r.periods) + 1);  // the header, a row per period
  EXPECT_EQ(csv[0], runner_csv_header());
  EXPECT_EQ(csv[1].rfind("0.000000,starting_up,startup,0,", 0), 0u) << csv[1];
  EXPECT_EQ(csv.back().rfind(last_row, 0), 0u) << csv.back();
  // Every board asked three times, nothing else sent (and nothing received).
  int requests = 0;
  for (const std::string& line : lines_of(f.dir + "/bus.log"))
    requests += line.find("#5B") != std::string::npos;
  EXPECT_EQ(requests, 26 * 3);
  EXPECT_EQ(static_cast<std::uint64_t>(requests), r.telemetry.frames_written);
}

// The state log's header and rows come from RunnerRecord's one column list: the names and
// order of the log as operators' tools read it, and as many values in a row as names.
TEST(RealtimeRunner, TheStateLogsColumnsAreTheRecordsOwnList) {
  std::string expected =
      "time_s,node_state,phase,faults,cycle_us,read_us,update_us,write_us,lateness_us,"
      "com_est_x_m,com_est_y_m,com_est_z_m,icp_est_x_m,icp_est_y_m";
  for (int j = 0; j < model::kNumJoints; ++j) {
    expected += std::string(",tau_") + model::kJointNames[j] + "_Nm";
  }
  EXPECT_EQ(runner_csv_header(), expected);
  RunnerRecord r;
  r.time_s = 1.25;
  r.node_state = static_cast<std::uint8_t>(NodeState::kRunning);
  r.phase = static_cast<std::uint8_t>(control::Phase::kOneFootBalance);
  r.faults = 5;
  r.cycle_ns = 123456;
  r.lateness_ns = 7049;
  r.com_W = {0.5, -0.25, 0.125};
  r.tau_Nm[3] = -2.5;
  std::ostringstream row;
  CsvStreamWriter writer(row);
  visit_columns(writer, r);
  const std::string text = row.str();
  EXPECT_EQ(text.rfind("1.250000,running,one_foot_balance,5,123.5,0.0,0.0,0.0,7.0,0.5,-0.25,0.125,"
                       "0,0,0,0,0,-2.5,",
                       0),
            0u)
      << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), ','),
            std::count(expected.begin(), expected.end(), ','));
}

TEST(RealtimeRunner, AStopBeforeTheStartSendsNoTorque) {
  Fixture f;
  RealtimeRunner runner(quiet_config(f), f.interfaces());
  std::vector<firmware_if::CanTransport*> buses;
  for (int b = 0; b < static_cast<int>(f.ports.size()); ++b) {
    buses.push_back(runner.wrap(*f.ports[static_cast<std::size_t>(b)], b));
  }
  ControllerNode node(f.topology, buses, model::icub_model(), control::ControllerConfig{});
  runner.request_stop();
  const RunnerReport r = runner.run(node);
  EXPECT_EQ(r.stop_cause, StopCause::kRequested);
  EXPECT_EQ(node.control_cycles(), 0u);
  for (const std::string& line : lines_of(f.dir + "/bus.log")) {
    EXPECT_EQ(line.find(" 10F#"), std::string::npos) << line;
  }
}

// A stretched wall clock: the controller's clock still advances one period per cycle (the same
// failed start-up at the same logical time), the wall clock by time_scale periods per cycle.
TEST(RealtimeRunner, ATimeScaleStretchesTheWallClockNotTheControllersClock) {
  Fixture f;
  RunnerConfig c = quiet_config(f);
  c.time_scale = 3.0;
  RealtimeRunner runner(c, f.interfaces());
  std::vector<firmware_if::CanTransport*> buses;
  for (int b = 0; b < static_cast<int>(f.ports.size()); ++b) {
    buses.push_back(runner.wrap(*f.ports[static_cast<std::size_t>(b)], b));
  }
  ControllerNode node(f.topology, buses, model::icub_model(), control::ControllerConfig{});
  const std::int64_t t0 = monotonic_now_ns();
  const RunnerReport r = runner.run(node);
  const std::int64_t wall_ns = monotonic_now_ns() - t0;
  EXPECT_EQ(r.final_state, NodeState::kFailed);
  const auto grid_periods = r.periods + r.schedule.missed_periods;
  EXPECT_GE(grid_periods, 61);
  EXPECT_LE(grid_periods, 61 + r.schedule.missed_periods);
  EXPECT_NEAR(r.ran_s, static_cast<double>(grid_periods - 1) * 1e-3, 1e-9);
  // A lower bound only (the schedule sleeps at least that long): 60 stretched periods.
  EXPECT_GE(wall_ns, 60 * 3'000'000);
  const std::vector<std::string> csv = lines_of(f.dir + "/state.csv");
  ASSERT_GE(csv.size(), 3u);
  EXPECT_EQ(csv[1].rfind("0.000000,", 0), 0u) << csv[1];
  EXPECT_EQ(csv[2].rfind("0.001000,", 0), 0u) << csv[2];  // one controller period per row
}

TEST(RealtimeRunner, ATimeScaleOutsideOneToAThousandIsRefused) {
  Fixture f;
  for (const double bad : {0.5, 0.0, -1.0, 1e9, std::nan("")}) {
    RunnerConfig c = quiet_config(f);
    c.time_scale = bad;
    EXPECT_THROW(RealtimeRunner(c, f.interfaces()), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace icub::hil
