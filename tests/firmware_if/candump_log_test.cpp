// firmware_if/candump_log.hpp: the `candump -l` line format byte for byte, and a recorded run
// read back by can-utils' log2asc (skipped when can-utils is not installed).
#include "firmware_if/candump_log.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "firmware_if/protocol.hpp"

namespace icub::firmware_if {
namespace {

std::string line(const CanFrame& f, const char* iface, std::int64_t t_ns) {
  char buf[96];
  const int n = format_candump_line(f, iface, t_ns, buf);
  return std::string(buf, static_cast<std::size_t>(n));
}

TEST(CandumpLog, LineFormat) {
  const CanFrame sp = encode_torque_setpoints({55.5, -55.5, 37.0, -37.0}, {55.5, 55.5, 37.0, 37.0});
  // +-55.5 N m and +-37 N m: the golden words of PROTOCOL.md section 3.
  EXPECT_EQ(line(sp, "can3", 1700000000000135000),
            "(1700000000.000135) can3 10F#666C9A934448BCB7\n");
  CanFrame empty;
  empty.id = 0x5;
  EXPECT_EQ(line(empty, "vcan0", 1999), "(0.000001) vcan0 005#\n");  // microseconds, truncated
  EXPECT_EQ(line(encode_ft(13, false, {100.0, -50.0, 0.0}, 1000.0), "can7", 12345678901234567),
            "(12345678.901234) can7 3DA#CD8C9A79008000\n");
  char small[10];
  EXPECT_EQ(format_candump_line(sp, "can3", 0, small), 0) << "too small a buffer writes nothing";
}

TEST(CandumpLog, RecordedRunReadsBackWithLog2asc) {
  VirtualBus bus;
  CandumpRecorder rec(1000);
  bus.set_observer(&rec.observer("can3"));
  VirtualBusPort host(bus, "host"), board(bus, "board");
  for (int k = 0; k < 5; ++k) {
    bus.advance_to(k * 1000000);
    const CanFrame sp = encode_torque_setpoints({0.002 * k, 0, 0, 0}, {37, 37, 37, 37});
    const CanFrame fb = encode_joint_feedback(1, 0.5, 0.0, 0.0);
    EXPECT_EQ(host.send({&sp, 1}), 1);
    EXPECT_EQ(board.send({&fb, 1}), 1);
  }
  bus.advance_to(10000000);
  ASSERT_EQ(rec.size(), 10u);
  const std::string path = ::testing::TempDir() + "run.log";
  {
    std::ofstream out(path);
    rec.write(out);
  }
  EXPECT_EQ(rec.size(), 0u);
  std::ifstream in(path);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(first, "(1700000000.000135) can3 10F#0000000000000000");
  EXPECT_EQ(second, "(1700000000.000270) can3 110#FA00000000000000");

  if (std::system("command -v log2asc >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "log2asc (Debian: can-utils) not installed";
  }
  const std::string asc = ::testing::TempDir() + "run.asc";
  ASSERT_EQ(std::system(("log2asc -I '" + path + "' -O '" + asc + "' can3").c_str()), 0);
  std::ifstream a(asc);
  std::stringstream text;
  text << a.rdbuf();
  const std::string s = text.str();
  // log2asc's times are relative to the first frame (0.5 N m = 250 = 0xFA); the setpoint of
  // tick 4, 4 ms later, carries 4 bits.
  EXPECT_NE(s.find("0.000000 1  10F             Rx   d 8 00 00 00 00 00 00 00 00"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("0.000135 1  110             Rx   d 8 FA 00 00 00 00 00 00 00"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("0.004000 1  10F             Rx   d 8 04 00 00 00 00 00 00 00"),
            std::string::npos)
      << s;
}

TEST(CandumpLog, RecorderKeepsTheNewestWhenFull) {
  CandumpRecorder rec(3);
  for (int k = 0; k < 5; ++k) {
    CanFrame f;
    f.id = static_cast<std::uint16_t>(k);
    rec.record(f, 0, k);
  }
  EXPECT_EQ(rec.size(), 3u);
  EXPECT_EQ(rec.overwritten(), 2u);
}

}  // namespace
}  // namespace icub::firmware_if
