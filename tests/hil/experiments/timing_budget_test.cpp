// The timing budget (hil/experiments/timing_budget.hpp, hil/experiments/timing_command.hpp): what
// is stable about it. Wall-clock figures are never asserted. (a) The logical latency of the
// lockstep: with the compute taken as zero, every tick's setpoints end on the wire at read_at + the
// setpoint frame's wire time (the buses idle at the read), exactly what the bus model gives, inside
// the period; with the clock, each tick's latency is that plus its host cycle. (b) The command's
// table and JSON: every series present, the counts equal the ticks run, options and files that are
// wrong exit 2 naming themselves. The instruction count of a tick is
// tests/hil/experiments/tick_instructions.cpp.
#include "hil/experiments/timing_budget.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "firmware_if/protocol.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "hil/experiments/timing_command.hpp"

namespace icub::hil {
namespace {

std::int64_t at(const TickTiming& t, TimingSeries s) { return t.ns[static_cast<std::size_t>(s)]; }

// The bus model's wire time of a setpoint frame (8 bytes, worst-case stuffing) on bus b.
std::int64_t setpoint_wire_time_ns(int b) {
  const firmware_if::Topology topology = firmware_if::default_topology();
  firmware_if::VirtualBusConfig c;
  c.bitrate_bps = topology.buses[static_cast<std::size_t>(b)].bitrate_bps;
  firmware_if::VirtualBus bus(c);
  const std::array<double, 4> zero{}, limit{1.0, 1.0, 1.0, 1.0};
  return bus.wire_time_ns(firmware_if::encode_torque_setpoints(zero, limit, nullptr));
}

TEST(TimingBudget, TheLogicalLatencyIsTheBusModelsAndFitsThePeriod) {
  TimingRunOptions o;
  o.clock = false;
  const TimingRun run = run_timing(PushExperiment{}, o);
  ASSERT_TRUE(run.result.recovered);
  ASSERT_TRUE(run.result.touched_down);
  ASSERT_GT(run.ticks.size(), 8000u);
  EXPECT_EQ(static_cast<std::uint64_t>(run.ticks.size()), run.control_cycles);
  EXPECT_EQ(run.dropped_ticks, 0);
  EXPECT_EQ(run.setpoint_buses, 7);
  // Every bus of the default topology runs at 1 Mbit/s: one wire time for all.
  const std::int64_t wire = setpoint_wire_time_ns(0);
  EXPECT_EQ(wire, 135000);
  for (int b = 1; b < 9; ++b) EXPECT_EQ(setpoint_wire_time_ns(b), wire);
  const std::int64_t T = run.period_ns, read_at = run.read_at_ns;
  int stepping_ticks = 0;
  for (std::size_t i = 0; i < run.ticks.size(); ++i) {
    const TickTiming& t = run.ticks[i];
    // No clock: nothing computed takes time.
    for (int k = 0; k <= static_cast<int>(TimingSeries::kCycle); ++k) {
      ASSERT_EQ(t.ns[static_cast<std::size_t>(k)], 0) << timing_series_name(TimingSeries(k));
    }
    if (i > 0) {
      ASSERT_EQ(t.period, run.ticks[i - 1].period + 1) << "tick " << i;
    }
    ASSERT_EQ(t.setpoint_buses, 7) << "period " << t.period;
    // The boards' frames are off the wire by the read, so each bus is idle when the setpoints
    // are queued: they end one frame time after the read, on every bus, every period.
    ASSERT_LE(t.feedback_end_ns, read_at) << "period " << t.period;
    ASSERT_EQ(at(t, TimingSeries::kSetpointWire), wire) << "period " << t.period;
    ASSERT_EQ(at(t, TimingSeries::kLatency), read_at + wire) << "period " << t.period;
    ASSERT_LE(at(t, TimingSeries::kLatency), T);
    ASSERT_FALSE(t.deadline_miss);
    if (t.phase == control::Phase::kStep) ++stepping_ticks;
  }
  EXPECT_GT(stepping_ticks, 500);  // the swing, 0.55 s

  const TimingReport r = summarise_timing({run}, "built-in", false);
  EXPECT_EQ(r.ticks, static_cast<std::int64_t>(run.ticks.size()));
  EXPECT_EQ(r.deadline_misses, 0);
  EXPECT_EQ(r.missing_setpoints, 0);
  const TimingStats& l = r.series[static_cast<std::size_t>(TimingSeries::kLatency)];
  EXPECT_EQ(l.p50_ns, read_at + wire);
  EXPECT_EQ(l.max_ns, read_at + wire);
  EXPECT_EQ(l.misses, 0);
  std::printf(
      "logical sensor-to-setpoint latency: %.3f ms (read at %.3f ms + %.3f ms on the "
      "wire), the boards' frames off the wire by %.3f ms, over %zu ticks\n",
      1e-6 * static_cast<double>(l.max_ns), 1e-6 * static_cast<double>(read_at),
      1e-6 * static_cast<double>(wire), 1e-6 * static_cast<double>(r.feedback_end_max_ns),
      run.ticks.size());
}

TEST(TimingBudget, TheMeasuredLatencyIsTheLogicalOnePlusTheHostCycle) {
  PushExperiment e;
  e.max_duration_s = 6.2;  // into the swing
  const TimingRun run = run_timing(e, {});
  ASSERT_GT(run.ticks.size(), 5000u);
  const std::int64_t wire = setpoint_wire_time_ns(0);
  int steps = 0;
  for (const TickTiming& t : run.ticks) {
    const std::int64_t cycle = at(t, TimingSeries::kCycle);
    ASSERT_EQ(cycle, at(t, TimingSeries::kRead) + at(t, TimingSeries::kUpdate) +
                         at(t, TimingSeries::kWrite));
    ASSERT_GT(at(t, TimingSeries::kUpdate), 0);
    // The controller's phases lie inside the update the node timed, on the same clock.
    std::int64_t phases = 0;
    for (TimingSeries s :
         {TimingSeries::kEstimation, TimingSeries::kStepping, TimingSeries::kDynamics,
          TimingSeries::kQp, TimingSeries::kTorques, TimingSeries::kSafety}) {
      ASSERT_GE(at(t, s), 0);
      phases += at(t, s);
    }
    ASSERT_LE(phases, at(t, TimingSeries::kUpdate));
    ASSERT_GT(at(t, TimingSeries::kQp), 0);  // never the safe stop here
    ASSERT_EQ(at(t, TimingSeries::kSetpointWire), wire);
    ASSERT_EQ(at(t, TimingSeries::kLatency),
              run.read_at_ns + cycle + at(t, TimingSeries::kSetpointWire));
    ASSERT_EQ(t.deadline_miss, at(t, TimingSeries::kLatency) > run.period_ns);
    if (t.phase == control::Phase::kStep) ++steps;
  }
  EXPECT_GT(steps, 100);
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(TimingCommand, TheTableAndTheJsonCountEveryTickRun) {
  const std::uint64_t ticks_per_run = run_timing(PushExperiment{}, {.clock = false}).ticks.size();
  const std::string json_path =
      (std::filesystem::path(::testing::TempDir()) / "timing_budget_test.json").string();
  TimingOptions o;
  o.repeat = 2;
  o.json_path = json_path;
  std::ostringstream out, err;
  ASSERT_EQ(timing_command(o, out, err), 0) << err.str();
  const std::string table = out.str();
  std::printf("%s", table.c_str());
  EXPECT_EQ(count(err.str(), "[timing] run "), 2) << err.str();
  const std::string n = std::to_string(2 * ticks_per_run);
  EXPECT_NE(table.find("2 runs, " + n + " control ticks"), std::string::npos);
  EXPECT_NE(table.find("deadline misses: "), std::string::npos);
  EXPECT_NE(table.find(" of " + n + " ticks"), std::string::npos);
  for (int k = 0; k < kNumTimingSeries; ++k) {
    const std::regex row("\n  " + std::string(timing_series_name(TimingSeries(k))) +
                         " +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9]+\n");
    EXPECT_TRUE(std::regex_search(table, row)) << timing_series_name(TimingSeries(k));
  }
  EXPECT_NE(table.find("step "), std::string::npos);  // the by-phase rows

  std::ifstream f(json_path);
  ASSERT_TRUE(f) << json_path;
  const nlohmann::json json = nlohmann::json::parse(f);  // throws on invalid JSON
  EXPECT_TRUE(json.at("experiment").is_string());
  EXPECT_EQ(json.at("clock"), "CLOCK_MONOTONIC");
  EXPECT_TRUE(json.at("realtime").is_string());
  EXPECT_EQ(json.at("runs"), 2);
  EXPECT_EQ(json.at("period_ns"), 1000000);
  EXPECT_EQ(json.at("read_at_ns"), 700000);
  EXPECT_EQ(json.at("setpoint_buses"), 7);
  EXPECT_EQ(json.at("ticks"), 2 * ticks_per_run);
  for (const char* key :
       {"dropped_ticks", "deadline_misses", "missing_setpoints", "feedback_end_max_ns"}) {
    EXPECT_TRUE(json.at(key).is_number_integer()) << key;
  }
  const nlohmann::json& series = json.at("series");
  ASSERT_EQ(series.size(), static_cast<std::size_t>(kNumTimingSeries));
  for (int k = 0; k < kNumTimingSeries; ++k) {
    const nlohmann::json& e = series[static_cast<std::size_t>(k)];
    EXPECT_EQ(e.at("name"), timing_series_name(TimingSeries(k)));
    EXPECT_EQ(e.at("count"), 2 * ticks_per_run) << e;
    for (const char* key : {"p50_ns", "p99_ns", "p99_9_ns", "max_ns", "misses"}) {
      EXPECT_TRUE(e.at(key).is_number_integer()) << key;
    }
  }
  const nlohmann::json& per_run = json.at("per_run");
  ASSERT_EQ(per_run.size(), 2u);
  for (const nlohmann::json& run : per_run) {
    EXPECT_EQ(run.at("ticks"), ticks_per_run);
    EXPECT_EQ(run.at("recovered"), true);
  }
  // The by-phase counts add up to the ticks.
  std::int64_t by_phase = 0;
  for (const nlohmann::json& p : json.at("by_phase")) {
    EXPECT_TRUE(p.at("phase").is_string());
    EXPECT_EQ(p.at("update").at("count"), p.at("host_cycle").at("count"));
    by_phase += p.at("update").at("count").get<std::int64_t>();
  }
  EXPECT_EQ(by_phase, static_cast<std::int64_t>(2 * ticks_per_run));
  std::filesystem::remove(json_path);
}

TEST(TimingCommand, BadInputExitsTwoNamingIt) {
  {
    TimingOptions o;
    o.repeat = 0;
    std::ostringstream out, err;
    EXPECT_EQ(timing_command(o, out, err), 2);
    EXPECT_NE(err.str().find("--repeat"), std::string::npos) << err.str();
  }
  {
    TimingOptions o;
    o.experiment_path = "/nonexistent/experiment.yaml";
    std::ostringstream out, err;
    EXPECT_EQ(timing_command(o, out, err), 2);
    EXPECT_NE(err.str().find("/nonexistent/experiment.yaml"), std::string::npos) << err.str();
  }
  {
    TimingOptions o;
    o.json_path = "/nonexistent/dir/timing.json";
    std::ostringstream out, err;
    EXPECT_EQ(timing_command(o, out, err), 2);
    EXPECT_NE(err.str().find("--json"), std::string::npos) << err.str();
    EXPECT_NE(err.str().find("/nonexistent/dir/timing.json"), std::string::npos);
    EXPECT_TRUE(out.str().empty()) << "nothing ran";
  }
  {
    // A 100 Hz experiment cannot run over the 1 kHz topology.
    const std::string path =
        (std::filesystem::path(::testing::TempDir()) / "timing_100hz.yaml").string();
    std::ofstream(path) << "experiment:\n  rate_hz: 100\n";
    TimingOptions o;
    o.experiment_path = path;
    std::ostringstream out, err;
    EXPECT_EQ(timing_command(o, out, err), 2);
    EXPECT_NE(err.str().find(path), std::string::npos) << err.str();
    EXPECT_NE(err.str().find("rate_hz"), std::string::npos) << err.str();
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace icub::hil
