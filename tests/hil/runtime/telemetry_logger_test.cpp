// hil/runtime/telemetry_logger.hpp: the CSV and candump files byte for byte; every candump line
// parses back to the frame, interface and time pushed; 1e5 records through small rings with the
// logger thread draining concurrently arrive complete and in order; overflows, unknown interfaces
// and a formatter's exception are reported; open errors name the file; logging does not allocate.
#include "hil/runtime/telemetry_logger.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

struct State {
  std::int64_t tick = 0;
  double q_rad = 0.0;
};

void format_state(std::ostream& out, const State& s) { out << s.tick << ',' << s.q_rad; }

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "telemetry_logger_" + std::to_string(::getpid()) + "_" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

firmware_if::CanFrame frame_of(int k) {
  firmware_if::CanFrame f;
  f.id = static_cast<std::uint16_t>((0x100 + 7 * k) & 0x7FF);
  f.dlc = static_cast<std::uint8_t>(k % 9);
  for (int i = 0; i < f.dlc; ++i)
    f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(k + 31 * i);
  return f;
}

// A `candump -l` line back into its parts.
struct Parsed {
  std::int64_t time_us = 0;
  std::string interface;
  firmware_if::CanFrame frame;
};

// "(<s>.<6 digits>) <interface> <3 hex>#<0..8 hex pairs>" (no std::regex: GCC 12 warns inside it
// under the sanitizers).
bool parse_candump(const std::string& line, Parsed& out) {
  auto digits = [](const std::string& t) {
    return !t.empty() && t.find_first_not_of("0123456789") == std::string::npos;
  };
  auto hex = [](const std::string& t) {
    return t.find_first_not_of("0123456789ABCDEF") == std::string::npos;
  };
  const std::size_t dot = line.find('.'), close = line.find(") "),
                    space = line.find(' ', close + 2), hash = line.find('#');
  if (line.empty() || line[0] != '(' || dot == std::string::npos || close == std::string::npos ||
      space == std::string::npos || hash != space + 4) {
    return false;
  }
  const std::string s = line.substr(1, dot - 1), us = line.substr(dot + 1, close - dot - 1),
                    id = line.substr(space + 1, 3), data = line.substr(hash + 1);
  out.interface = line.substr(close + 2, space - close - 2);
  if (!digits(s) || !digits(us) || us.size() != 6 || out.interface.empty() || !hex(id) ||
      id[0] > '7' || !hex(data) || data.size() % 2 != 0 || data.size() > 16) {
    return false;
  }
  out.time_us = std::stoll(s) * 1'000'000 + std::stoll(us);
  out.frame = {};
  out.frame.id = static_cast<std::uint16_t>(std::stoi(id, nullptr, 16));
  out.frame.dlc = static_cast<std::uint8_t>(data.size() / 2);
  for (std::size_t i = 0; i < data.size() / 2; ++i) {
    out.frame.data[i] = static_cast<std::uint8_t>(std::stoi(data.substr(2 * i, 2), nullptr, 16));
  }
  return true;
}

TelemetryLoggerConfig both_logs(const std::string& name) {
  TelemetryLoggerConfig c;
  c.csv_path = temp_path(name + ".csv");
  c.csv_header = "tick,q_rad";
  c.candump_path = temp_path(name + ".log");
  c.interfaces = {"can0", "can3"};
  c.idle_sleep_ns = 100'000;
  return c;
}

TEST(TelemetryLogger, WritesBothFilesByteForByte) {
  const TelemetryLoggerConfig config = both_logs("bytes");
  TelemetryLogger<State> logger(config, format_state);
  logger.start();
  constexpr int kRecords = 1000;  // fewer than either ring holds: nothing can be dropped
  std::string expected_csv = "tick,q_rad\n";
  std::string expected_log;
  for (int k = 0; k < kRecords; ++k) {
    const State s{k, 0.25 * k};
    ASSERT_TRUE(logger.log_state(s));
    std::ostringstream row;
    format_state(row, s);
    expected_csv += row.str() + "\n";
    const std::int64_t t_ns = 1'000'000LL * k + 135'000;
    ASSERT_TRUE(logger.log_frame(t_ns, k % 2, frame_of(k)));
    char line[96];
    const int n = firmware_if::format_candump_line(frame_of(k), k % 2 ? "can3" : "can0",
                                                   config.candump_offset_ns + t_ns, line);
    expected_log.append(line, static_cast<std::size_t>(n));
  }
  const TelemetryStats stats = logger.stop();
  EXPECT_EQ(stats.states_written, static_cast<std::uint64_t>(kRecords));
  EXPECT_EQ(stats.frames_written, static_cast<std::uint64_t>(kRecords));
  EXPECT_EQ(stats.states_dropped, 0u);
  EXPECT_EQ(stats.frames_dropped, 0u);
  EXPECT_TRUE(stats.error.empty()) << stats.error;
  EXPECT_EQ(read_file(config.csv_path), expected_csv);
  const std::string log = read_file(config.candump_path);
  EXPECT_EQ(log, expected_log);

  // Independently of the formatter: each line parses back to what was pushed.
  const std::vector<std::string> lines = lines_of(log);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kRecords));
  EXPECT_EQ(lines[0], "(1700000000.000135) can0 100#");
  EXPECT_EQ(lines[1], "(1700000000.001135) can3 107#01");
  Parsed bad;
  EXPECT_FALSE(parse_candump("(1700000000.00113) can3 107#01", bad)) << "the parser checks";
  EXPECT_FALSE(parse_candump("(1700000000.001135) can3 107#0", bad));
  for (int k = 0; k < kRecords; ++k) {
    Parsed p;
    ASSERT_TRUE(parse_candump(lines[static_cast<std::size_t>(k)], p))
        << lines[static_cast<std::size_t>(k)];
    EXPECT_EQ(p.time_us, 1'700'000'000'000'000LL + 1000LL * k + 135);
    EXPECT_EQ(p.interface, k % 2 ? "can3" : "can0");
    EXPECT_EQ(p.frame, frame_of(k)) << k;
  }
  EXPECT_EQ(logger.stop().states_written, static_cast<std::uint64_t>(kRecords)) << "idempotent";
  std::remove(config.csv_path.c_str());
  std::remove(config.candump_path.c_str());
}

TEST(TelemetryLogger, ManyRecordsThroughSmallRingsArriveInOrder) {
  TelemetryLoggerConfig config = both_logs("many");
  config.state_ring_records = 256;
  config.frame_ring_records = 256;
  TelemetryLogger<State> logger(config, format_state);
  logger.start();
  constexpr int kRecords = 100'000;
  // A producer that waits when a ring is full (a test's, not the loop's, behaviour): the logger
  // thread must drain concurrently for this to finish.
  std::thread producer([&] {
    for (int k = 0; k < kRecords; ++k) {
      while (!logger.log_state({k, 0.5})) std::this_thread::yield();
      while (!logger.log_frame(k, 0, frame_of(k))) std::this_thread::yield();
    }
  });
  producer.join();
  const TelemetryStats stats = logger.stop();
  EXPECT_EQ(stats.states_written, static_cast<std::uint64_t>(kRecords));
  EXPECT_EQ(stats.frames_written, static_cast<std::uint64_t>(kRecords));
  const std::vector<std::string> rows = lines_of(read_file(config.csv_path));
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kRecords) + 1);
  for (int k = 0; k < kRecords; ++k) {
    ASSERT_EQ(rows[static_cast<std::size_t>(k) + 1], std::to_string(k) + ",0.5");
  }
  const std::vector<std::string> frames = lines_of(read_file(config.candump_path));
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kRecords));
  for (int k = 0; k < kRecords; k += 997) {
    Parsed p;
    ASSERT_TRUE(parse_candump(frames[static_cast<std::size_t>(k)], p));
    EXPECT_EQ(p.frame, frame_of(k));
  }
  std::remove(config.csv_path.c_str());
  std::remove(config.candump_path.c_str());
}

TEST(TelemetryLogger, OverflowsAndUnknownInterfacesAreReported) {
  TelemetryLoggerConfig config = both_logs("drops");
  config.state_ring_records = 16;
  config.frame_ring_records = 8;
  TelemetryLogger<State> logger(config, format_state);
  // Not started: nothing drains until stop(), which then drains in this thread.
  int accepted = 0;
  for (int k = 0; k < 20; ++k) accepted += logger.log_state({k, 1.0}) ? 1 : 0;
  EXPECT_EQ(accepted, 16);
  EXPECT_EQ(logger.states_dropped(), 4u);
  EXPECT_TRUE(logger.log_frame(0, 2, frame_of(1)));  // no interface 2
  EXPECT_TRUE(logger.log_frame(0, -1, frame_of(2)));
  int frames_accepted = 0;
  for (int k = 0; k < 9; ++k) frames_accepted += logger.log_frame(10, 1, frame_of(k)) ? 1 : 0;
  EXPECT_EQ(frames_accepted, 6);
  EXPECT_EQ(logger.frames_dropped(), 3u);
  const TelemetryStats stats = logger.stop();
  EXPECT_EQ(stats.states_written, 16u);
  EXPECT_EQ(stats.states_dropped, 4u);
  EXPECT_EQ(stats.frames_unknown_interface, 2u);
  EXPECT_EQ(stats.frames_written, 6u);
  EXPECT_EQ(stats.frames_dropped, 3u);
  const std::vector<std::string> rows = lines_of(read_file(config.csv_path));
  ASSERT_EQ(rows.size(), 17u);
  EXPECT_EQ(rows.back(), "15,1");
  EXPECT_EQ(lines_of(read_file(config.candump_path)).size(), 6u);
  std::remove(config.csv_path.c_str());
  std::remove(config.candump_path.c_str());
}

TEST(TelemetryLogger, AFormattersExceptionIsReportedNotFatal) {
  TelemetryLoggerConfig config = both_logs("throws");
  config.candump_path.clear();
  TelemetryLogger<State> logger(config, [](std::ostream& out, const State& s) {
    if (s.tick == 3) throw std::runtime_error("boom at tick 3");
    out << s.tick;
  });
  logger.start();
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(logger.log_state({k, 0.0}));
  const TelemetryStats stats = logger.stop();
  EXPECT_NE(stats.error.find("the logger thread stopped: boom at tick 3"), std::string::npos)
      << stats.error;
  EXPECT_FALSE(logger.log_frame(0, 0, frame_of(0))) << "no bus log configured";
  std::remove(config.csv_path.c_str());
}

TEST(TelemetryLogger, ConfigurationErrorsNameTheFile) {
  TelemetryLoggerConfig config;
  config.csv_path = "/nonexistent-telemetry-dir/state.csv";
  try {
    TelemetryLogger<State> logger(config, format_state);
    ADD_FAILURE() << "opened a file in a missing directory";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'/nonexistent-telemetry-dir/state.csv'"), std::string::npos) << what;
    EXPECT_NE(what.find("state log"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
  config.csv_path.clear();
  config.candump_path = "/nonexistent-telemetry-dir/bus.log";
  try {
    TelemetryLogger<State> logger(config, format_state);
    ADD_FAILURE() << "opened a file in a missing directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bus log '/nonexistent-telemetry-dir/bus.log'"),
              std::string::npos)
        << e.what();
  }
  config.candump_path.clear();
  config.interfaces = {"can 0"};
  EXPECT_THROW(TelemetryLogger<State>(config, format_state), std::invalid_argument);
  config.interfaces = {"can0"};
  config.state_ring_records = 1000;
  config.csv_path = temp_path("ring.csv");
  EXPECT_THROW(TelemetryLogger<State>(config, format_state), std::invalid_argument);
  std::remove(config.csv_path.c_str());

  TelemetryLogger<State> none(TelemetryLoggerConfig{}, format_state);
  EXPECT_FALSE(none.log_state({1, 1.0})) << "no state log configured";
  none.start();
  EXPECT_THROW(none.start(), std::logic_error);
  EXPECT_EQ(none.stop().states_written, 0u);
}

TEST(TelemetryLogger, LoggingDoesNotAllocate) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "sanitised build: ASan owns malloc";
  const TelemetryLoggerConfig config = both_logs("alloc");
  TelemetryLogger<State> logger(config, format_state);
  logger.start();  // the logger thread's allocations are its own (the guard counts this thread)
  std::size_t allocations = 0;
  std::uint64_t frames_accepted = 0;
  {
    const testing::AllocationGuard guard;
    for (int k = 0; k < 2000; ++k) {
      (void)logger.log_state({k, 0.0});  // refusals: states_dropped(), checked below
      frames_accepted += logger.log_frame(k, 1, frame_of(k)) ? 1 : 0;
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(frames_accepted + logger.frames_dropped(), 2000u);
  EXPECT_EQ(logger.stop().states_written + logger.states_dropped(), 2000u);
  std::remove(config.csv_path.c_str());
  std::remove(config.candump_path.c_str());
}

}  // namespace
}  // namespace icub::hil
