// hil/sil/fault_injector.hpp on the lockstep SIL (hil/sil/can_loop.hpp): a frame fault that ends
// removes its own faults only (the others on the ports go on), and a babbling node on the IMU
// bus is detected (the IMU invalid) within the silent-board bound, the safe stop after it.
#include "hil/sil/fault_injector.hpp"

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "hil/sil/can_loop.hpp"
#include "hil/sil/fault_scenario.hpp"

namespace icub::hil {
namespace {

// Runs several injectors on one loop (the loop has one hook).
class Hooks final : public PeriodHook {
 public:
  Hooks(FaultInjector& a, FaultInjector& b) : a_(&a), b_(&b) {}
  void before_period(CanLoop& loop, double t_s) noexcept override {
    a_->before_period(loop, t_s);
    b_->before_period(loop, t_s);
  }
  void after_period(CanLoop& loop, double t_s) noexcept override {
    a_->after_period(loop, t_s);
    b_->after_period(loop, t_s);
  }

 private:
  FaultInjector* a_;
  FaultInjector* b_;
};

double now_s(const CanLoop& loop) {
  return 1e-9 * static_cast<double>(loop.cycles() * loop.period_ns());
}

int sets_in_use(const FaultSets& s) {
  int n = 0;
  for (const bool used : s.used) n += used ? 1 : 0;
  return n;
}

FaultInjectingTransport& port(CanLoop& loop, int b) {
  FaultInjectingTransport* p = loop.faults(b);
  if (p == nullptr) std::abort();  // the loop is built with fault_ports
  return *p;
}

int bus_index(const CanLoop& loop, const std::string& name) {
  const firmware_if::Topology& t = loop.node().interface().topology();
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    if (t.buses[b].name == name) return static_cast<int>(b);
  }
  return -1;
}

// A scenario on a bus (-1: all), as a scenario file would give it (the start is the injector's).
FaultScenario scenario(FaultKind kind, int bus, FrameDirection direction = FrameDirection::kBoth) {
  FaultScenario s;
  s.name = fault_kind_name(kind);
  s.kind = kind;
  s.where.bus_index = bus;
  s.where.direction = direction;
  s.when.from = FaultClock::kRun;
  return s;
}

TEST(FaultInjector, EndingOneFrameFaultLeavesTheOthers) {
  CanLoopConfig config;
  config.fault_ports = true;
  CanLoop loop(config);
  const double period = 1e-9 * static_cast<double>(loop.period_ns());
  // Duplicated frames on left_hip both ways for 5 cycles; frames 2 cycles late on every bus to
  // the host to the end; a test's own send fault on right_arm.
  const int hip = bus_index(loop, "left_hip"), arm = bus_index(loop, "right_arm");
  FaultScenario dup = scenario(FaultKind::kDuplicatedFrames, hip);
  dup.when.duration_cycles = 5;
  dup.parameters.probability = 0.5;
  FaultScenario late = scenario(FaultKind::kLateFrames, -1, FrameDirection::kToHost);
  late.parameters.delay_cycles = 2;
  const double t0 = now_s(loop) + 2 * period;
  FaultInjector a(dup, t0, period), b(late, t0, period);
  a.attach(loop);
  b.attach(loop);
  Hooks hooks(a, b);
  loop.set_period_hook(&hooks);
  FrameFaults own;
  own.drop_probability = 0.01;
  ASSERT_GE(port(loop, arm).add_send_faults(own), 0);
  for (int k = 0; k < 4; ++k) loop.step();
  EXPECT_EQ(sets_in_use(port(loop, hip).receive_faults()), 2) << "both faults on";
  EXPECT_EQ(sets_in_use(port(loop, hip).send_faults()), 1) << "the duplication";
  for (int k = 0; k < 10; ++k) loop.step();
  ASSERT_GE(a.observation().end_s, 0.0) << "the duplication ended";
  EXPECT_LT(b.observation().end_s, 0.0) << "the delay goes on";
  for (int bus = 0; bus < loop.num_buses(); ++bus) {
    const FaultSets& rx = port(loop, bus).receive_faults();
    ASSERT_EQ(sets_in_use(rx), 1) << "bus " << bus << ": the delay only";
    for (int s = 0; s < FaultSets::kMax; ++s) {
      if (rx.used[static_cast<std::size_t>(s)]) {
        EXPECT_EQ(rx.sets[static_cast<std::size_t>(s)].delay_cycles, 2) << bus;
        EXPECT_EQ(rx.sets[static_cast<std::size_t>(s)].duplicate_probability, 0.0) << bus;
      }
    }
    EXPECT_EQ(sets_in_use(port(loop, bus).send_faults()), bus == arm ? 1 : 0) << bus;
  }
  EXPECT_TRUE(loop.node().running());
  loop.set_period_hook(nullptr);
}

TEST(FaultInjector, ABabblingNodeOnTheImuBusIsDetected) {
  CanLoop loop;
  for (int k = 0; k < 300; ++k) loop.step();  // the estimator ready (its gyro-bias window)
  const double period = 1e-9 * static_cast<double>(loop.period_ns());
  FaultScenario s = scenario(FaultKind::kBabblingNode, bus_index(loop, "imu"));
  s.parameters.id = 0x000;
  s.parameters.frames_per_cycle = 16;
  FaultInjector injector(s, now_s(loop) + 2 * period, period);
  injector.attach(loop);
  for (int k = 0; k < 60; ++k) loop.step();
  loop.set_period_hook(nullptr);
  const FaultObservation& o = injector.observation();
  ASSERT_GE(o.start_s, 0.0);
  ASSERT_GE(o.detected_s, 0.0) << "the IMU's bus has no joint: its IMU is the source to watch";
  EXPECT_FALSE(loop.node().sensors().imu.status.valid);
  EXPECT_LE(o.detected_s - o.start_s, 0.012 + 1e-9) << "the silent-board bound";
  // The IMU lost is not a stop: the base comes from the feet.
  EXPECT_LT(o.safe_stop_s, 0.0);
  EXPECT_NE(loop.controller().command().degraded & control::kDegradedImu, 0u);
}

}  // namespace
}  // namespace icub::hil
