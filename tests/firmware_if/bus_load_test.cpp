// firmware_if/bus_load.hpp against hand arithmetic on the default topology
// (firmware_if/PROTOCOL.md: 135 bits for 8 data bytes, 125 for 7, 115 for 6), the limit, and the
// detection bounds.
#include "firmware_if/bus_load.hpp"

#include <string>

#include <gtest/gtest.h>

namespace icub::firmware_if {
namespace {

const BusLoad& bus_named(const std::vector<BusLoad>& loads, const std::string& name) {
  for (const BusLoad& b : loads)
    if (b.bus == name) return b;
  throw std::logic_error("no bus " + name);
}

TEST(BusLoad, DefaultTopologyByHand) {
  const std::vector<BusLoad> loads = bus_loads(default_topology());
  ASSERT_EQ(loads.size(), 9u);
  // An arm: setpoints 1000 x 135 + 4 x feedback 1000 x 135 + 4 x STATUS 10 x 135 (periodic),
  // 4 x 100 x 135 on change (sporadic), 2 x 20 x 135 polling.
  const BusLoad& arm = bus_named(loads, "left_arm");
  EXPECT_DOUBLE_EQ(arm.periodic_bps, 135000.0 + 540000.0 + 5400.0);
  EXPECT_DOUBLE_EQ(arm.sporadic_bps, 54000.0);
  EXPECT_DOUBLE_EQ(arm.polling_bps, 5400.0);
  EXPECT_DOUBLE_EQ(arm.load(), 0.7398);
  EXPECT_DOUBLE_EQ(arm.every_cycle_busy_s, 5 * 135e-6);
  EXPECT_FALSE(arm.over_limit());
  // Three joints: 135 + 405 + 4.05 + 40.5 + 5.4 kbit/s.
  EXPECT_DOUBLE_EQ(bus_named(loads, "left_hip").total_bps(), 589950.0);
  // Both foot F/T: 2 boards x (force + torque) x 1000 x 125 bits, plus polling.
  const BusLoad& ft = bus_named(loads, "feet_ft");
  EXPECT_DOUBLE_EQ(ft.periodic_bps, 500000.0);
  EXPECT_DOUBLE_EQ(ft.total_bps(), 505400.0);
  // IMU: quaternion 135 + gyro 115 + accelerometer 115 bits at 1 kHz.
  EXPECT_DOUBLE_EQ(bus_named(loads, "imu").periodic_bps, 365000.0);
  for (const BusLoad& b : loads) EXPECT_FALSE(b.over_limit()) << b.bus;
}

TEST(BusLoad, AFootFtOnALegBusIsRefused) {
  // The feet_ft bus's reason (docs/results.md, CAN buses): 589.95 + 250 kbit/s = 84% > 80%.
  std::string yaml = default_topology_yaml();
  const std::string from = "      - {address: 3, joint: l_hip_yaw}\n";
  const std::size_t at = yaml.find(from);
  ASSERT_NE(at, std::string::npos);
  yaml.insert(at + from.size(),
              "      - {address: 13, strain: l_foot_ft, rate_hz: 1000, force_full_scale_N: 1000, "
              "torque_full_scale_Nm: 60}\n");
  const std::string dup =
      "      - {address: 13, strain: l_foot_ft, rate_hz: 1000, force_full_scale_N: 1000, "
      "torque_full_scale_Nm: 60}\n      - {address: 12";
  const std::size_t second = yaml.find(dup);
  ASSERT_NE(second, std::string::npos);
  yaml.erase(second, dup.size() - std::string("      - {address: 12").size());
  const std::vector<BusLoad> loads = bus_loads(parse_topology(yaml, "leg_ft.yaml"));
  const BusLoad& hip = bus_named(loads, "left_hip");
  EXPECT_DOUBLE_EQ(hip.total_bps(), 589950.0 + 250000.0);
  EXPECT_TRUE(hip.over_limit());
  EXPECT_FALSE(bus_named(loads, "feet_ft").over_limit());
}

TEST(BusLoad, DetectionBoundsFromTheRates) {
  const std::vector<DetectionBound> d = detection_bounds(default_topology());
  ASSERT_EQ(d.size(), 4u);
  // Silent board: (10 + 1) periods + one 1 ms feedback interval. Fault word: the 10 ms sporadic
  // STATUS limit + 1 ms queueing + 1 ms read. Stale sensor: like the silent board. Watchdog: 20 ms.
  EXPECT_DOUBLE_EQ(d[0].bound_s, 0.012);
  EXPECT_DOUBLE_EQ(d[1].bound_s, 0.012);
  EXPECT_DOUBLE_EQ(d[2].bound_s, 0.012);
  EXPECT_DOUBLE_EQ(d[3].bound_s, 0.02);
  // Without the sporadic STATUS the fault word waits for the 10 Hz periodic one.
  std::string yaml = default_topology_yaml();
  const std::string from = "status_sporadic_max_hz: 100";
  yaml.replace(yaml.find(from), from.size(), "status_sporadic_max_hz: 0");
  const std::vector<DetectionBound> slow =
      detection_bounds(parse_topology(yaml, "no_sporadic.yaml"));
  EXPECT_DOUBLE_EQ(slow[1].bound_s, 0.1 + 0.002);
}

}  // namespace
}  // namespace icub::firmware_if
