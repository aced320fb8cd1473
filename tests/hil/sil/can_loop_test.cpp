// SIL mode 1 (hil/sil/can_loop.hpp): the paper's push experiment over the virtual CAN buses, as the
// README's demo runs it. It recovers; two runs give the same CSV and the same candump log, byte
// for byte; the logical latency: every setpoint frame is on its bus inside the period whose
// feedback it was computed from (after the host's read, before the period's end), and the
// controller saw that period's samples; no heap over 2000 periods.
#include "hil/sil/can_loop.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/protocol.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "tests/tools/alloc_counter.hpp"

namespace icub::hil {
namespace {

PushExperiment paper() {
  return load_push_experiment(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml");
}

TEST(CanLoop, ThePaperExperimentRecoversOverCan) {
  const PushExperiment e = paper();
  PushRunOptions run;
  run.transport = PushTransport::kCan;
  const PushResult r = run_push_experiment(e, nullptr, nullptr, run);
  std::printf("%s", format_push_result(e, r).c_str());
  ASSERT_TRUE(r.can.used);
  EXPECT_TRUE(r.triggered);
  ASSERT_TRUE(r.touched_down);
  EXPECT_LT(r.landing_error_m, 0.01);
  EXPECT_GT(r.icp_margin_at_touchdown_m, 0.0);
  EXPECT_FALSE(r.fall.fallen);
  EXPECT_LT(r.safe_stop_s, 0.0);
  EXPECT_LT(r.settle_speed_mps, 0.01);
  EXPECT_TRUE(r.recovered);
  // The buses: nine, nothing refused, nothing from strangers, every setpoint queued; the boards'
  // start-up took a dozen periods on the crane.
  EXPECT_EQ(r.can.buses, 9);
  EXPECT_EQ(r.can.rejected, 0u);
  EXPECT_EQ(r.can.unknown_source, 0u);
  EXPECT_EQ(r.can.send_failures, 0u);
  EXPECT_GT(r.can.crane_cycles, 5);
  EXPECT_LT(r.can.crane_cycles, 30);
  EXPECT_LT(r.can.busiest_load, 0.8);  // the topology's limit; the budget says 74% at most
}

TEST(CanLoop, TheSameRunGivesTheSameBytes) {
  PushExperiment e = paper();
  e.max_duration_s = 6.2;  // through the trigger and most of the swing
  std::string csv[2], candump[2];
  for (int k = 0; k < 2; ++k) {
    std::ostringstream c, d;
    PushRunOptions run;
    run.transport = PushTransport::kCan;
    run.candump = &d;
    run_push_experiment(e, &c, nullptr, run);
    csv[k] = c.str();
    candump[k] = d.str();
  }
  EXPECT_GT(csv[0].size(), 100000u);
  EXPECT_GT(candump[0].size(), 1000000u);
  EXPECT_TRUE(csv[0] == csv[1]) << "the CSV logs differ";
  EXPECT_TRUE(candump[0] == candump[1]) << "the candump logs differ";
}

// Every frame's wire time and kind, by bus.
class FrameLog final : public firmware_if::BusObserver {
 public:
  struct Entry {
    std::uint16_t id;
    std::int64_t start_ns, end_ns;
  };
  explicit FrameLog(std::size_t capacity) { entries.reserve(capacity); }
  void on_frame(const firmware_if::CanFrame& f, int, std::int64_t start_ns,
                std::int64_t end_ns) noexcept override {
    if (entries.size() < entries.capacity()) entries.push_back({f.id, start_ns, end_ns});
  }
  std::vector<Entry> entries;
};

TEST(CanLoop, EverySetpointLeavesInThePeriodOfTheFeedbackItUsed) {
  CanLoopConfig config;
  auto loop = std::make_unique<CanLoop>(config);
  const std::int64_t T = loop->period_ns();
  std::vector<std::unique_ptr<FrameLog>> logs;
  for (int b = 0; b < loop->num_buses(); ++b) {
    logs.push_back(std::make_unique<FrameLog>(200000));
    loop->bus(b).set_observer(logs.back().get());
  }
  const std::int64_t first = loop->cycles();
  constexpr int kCycles = 3000;  // on two feet, then the CoM moving toward the left foot
  for (int k = 0; k < kCycles; ++k) {
    const sim::SensorReadings before = loop->readings();
    loop->step();
    // The controller's inputs are this period's samples (1 icubdeg encoders), received in this
    // period before the read: aged by their wait for it only.
    const control::SensorState& s = loop->node().sensors();
    const double read_at_s = 1e-9 * static_cast<double>(config.read_at_ns);
    for (int j = 0; j < model::kNumJoints; ++j) {
      ASSERT_GT(s.joint_status[j].age_s, 0.0) << "joint " << j << " period " << k;
      ASSERT_LT(s.joint_status[j].age_s, read_at_s) << "joint " << j << " period " << k;
      ASSERT_NEAR(s.joint_position_rad[j], before.joint_position_rad[j], 1e-4);
    }
    for (int f = 0; f < 2; ++f) ASSERT_LT(s.foot_ft[f].status.age_s, read_at_s);
    ASSERT_LT(s.imu.status.age_s, read_at_s);
    ASSERT_TRUE(loop->node().running());
  }
  std::int64_t worst_setpoint_ns = 0, worst_feedback_ns = 0;
  int buses_with_setpoints = 0;
  for (int b = 0; b < loop->num_buses(); ++b) {
    std::vector<int> per_period(kCycles, 0);
    for (const FrameLog::Entry& f : logs[b]->entries) {
      const std::int64_t period = f.start_ns / T - first;
      ASSERT_GE(period, 0);
      ASSERT_LT(period, kCycles);
      const std::int64_t offset = f.end_ns - (first + period) * T;
      const bool setpoint = f.id == 0x10F;
      if (setpoint) {
        ++per_period[static_cast<std::size_t>(period)];
        EXPECT_GE(f.start_ns - (first + period) * T,
                  config.read_at_ns);  // at the read (lockstep: no compute time)
        EXPECT_LE(offset, T) << "bus " << b << " period " << period;  // before the next
        worst_setpoint_ns = std::max(worst_setpoint_ns, offset);
      } else if (((f.id >> 8) & 7) == 1 && (f.id & 0xF) == firmware_if::kTypeJointFeedback) {
        EXPECT_LE(offset, config.read_at_ns) << "feedback after the host's read";
        worst_feedback_ns = std::max(worst_feedback_ns, offset);
      }
    }
    if (per_period[0] == 0) continue;  // a bus without joint boards
    ++buses_with_setpoints;
    for (int k = 0; k < kCycles; ++k) ASSERT_EQ(per_period[k], 1) << "bus " << b << " " << k;
  }
  EXPECT_EQ(buses_with_setpoints, 7);
  std::printf(
      "sensor-to-setpoint: feedback on the wire by %.3f ms, setpoints by %.3f ms of the "
      "1 ms period\n",
      1e-6 * static_cast<double>(worst_feedback_ns), 1e-6 * static_cast<double>(worst_setpoint_ns));
}

TEST(CanLoop, NoHeapInThePeriod) {
  if (!testing::kAllocationCountingAvailable) GTEST_SKIP() << "allocation counting off (ASan)";
  auto loop = std::make_unique<CanLoop>();
  for (int k = 0; k < 200; ++k) loop->step();
  loop->controller().request_one_foot_balance();
  testing::AllocationGuard guard;
  for (int k = 0; k < 2000; ++k) loop->step();
  EXPECT_EQ(guard.count(), 0u);
}

}  // namespace
}  // namespace icub::hil
