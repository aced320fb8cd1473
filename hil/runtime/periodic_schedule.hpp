// The control loop's clock: releases on an absolute grid of CLOCK_MONOTONIC, start + k period
// (clock_nanosleep TIMER_ABSTIME), so that a tick's duration never shifts the ones after it.
//
// Overruns. A tick overruns when it ends (wait_next is called) after the next release. Both
// policies then skip the releases that have passed, so the loop stays on the grid: the next tick
// starts at the first release at or after the end of the late one (never a burst of catch-up
// ticks), and the skipped releases are counted as missed periods.
//   kLenient (shared CI machines, SIL in real time): count, skip, never fault.
//   kStrict (the robot): the schedule faults when more than max_consecutive_overruns overruns
//     follow one another, or when a tick ends more than hard_deadline_ns after its own release
//     (a deadline miss, also checked on ticks that do not overrun). The fault is latched; the
//     schedule keeps releasing on the grid so that the runner can run its safe stop.
// An overrun that skips several periods counts once toward the consecutive overruns; the hard
// deadline is what bounds a single long tick.
//
// ReleaseSchedule is that logic alone, fed the time at which each tick ended (no clock, so that
// tests drive it with made-up times); PeriodicSchedule adds the clock and the sleep.
//
//   PeriodicSchedule schedule(1'000'000, {.policy = OverrunPolicy::kStrict});
//   schedule.start();
//   while (!stop_requested()) {
//     tick();
//     if (schedule.wait_next().fault) safe_stop();
//   }
#pragma once

#include <cstdint>

#include "control/config_fields.hpp"

namespace icub::hil {

enum class OverrunPolicy { kLenient, kStrict };

struct OverrunConfig {
  OverrunPolicy policy = OverrunPolicy::kLenient;
  int max_consecutive_overruns = 2;  // strict: the third overrun in a row faults (0: the first)
  // A tick ending later than this after its own release is a deadline miss (counted under
  // both policies, a fault under kStrict); 0: no hard deadline.
  std::int64_t hard_deadline_ns = 0;
};

template <class V>
void visit(V& v, OverrunConfig& c) {
  using namespace config;
  v.choice("policy", c.policy,
           {{"lenient", OverrunPolicy::kLenient}, {"strict", OverrunPolicy::kStrict}},
           "strict: overruns past the limits are a fault (the robot); lenient: count and skip");
  v.integer("max_consecutive_overruns", c.max_consecutive_overruns,
            "strict: this many overruns in a row are tolerated", at_least(0));
  v.integer("hard_deadline_ns", c.hard_deadline_ns,
            "ns, a tick ending later than this after its release is a deadline miss (0: none)",
            at_least(0, 1'000'000'000LL));
}

enum class ScheduleFault { kNone, kConsecutiveOverruns, kHardDeadline };
const char* describe(ScheduleFault fault) noexcept;

// What happened to the tick that just ended, and when the next one starts.
struct ReleaseDecision {
  std::int64_t release_ns = 0;      // the next release (absolute)
  bool overrun = false;             // the tick ended after the release that should have followed it
  std::int64_t missed_periods = 0;  // releases skipped because of it (>= 1 on an overrun)
  std::int64_t lateness_ns = 0;     // how far after that release it ended (> 0 on an overrun)
  std::int64_t tick_ns = 0;         // from the tick's own release to its end
  bool deadline_miss = false;       // tick_ns > hard_deadline_ns (when one is set)
  bool fault = false;               // strict: this tick broke a limit (see faulted())
};

struct ScheduleCounters {
  std::int64_t releases = 0;  // ticks released, the first one included
  std::int64_t overruns = 0;
  std::int64_t missed_periods = 0;
  std::int64_t deadline_misses = 0;
  std::int64_t worst_lateness_ns = 0;  // over the overruns
  std::int64_t worst_tick_ns = 0;
  int consecutive_overruns = 0;  // the current run of overruns
};

class ReleaseSchedule {
 public:
  // The first release is start_ns. Throws std::invalid_argument for period_ns <= 0, a negative
  // max_consecutive_overruns or hard_deadline_ns.
  ReleaseSchedule(std::int64_t start_ns, std::int64_t period_ns, const OverrunConfig& config);

  // The current tick ended at now_ns: the decision, and the next release becomes current.
  [[nodiscard]] ReleaseDecision on_tick_end(std::int64_t now_ns) noexcept;
  // Back to a first release at start_ns; counters and fault cleared.
  void restart(std::int64_t start_ns) noexcept;

  std::int64_t start_ns() const noexcept { return start_ns_; }
  std::int64_t period_ns() const noexcept { return period_ns_; }
  std::int64_t release_ns() const noexcept { return release_ns_; }  // of the current tick
  const OverrunConfig& config() const noexcept { return config_; }
  const ScheduleCounters& counters() const noexcept { return counters_; }
  bool faulted() const noexcept { return fault_ != ScheduleFault::kNone; }
  ScheduleFault fault() const noexcept { return fault_; }  // the first one

 private:
  std::int64_t start_ns_;
  std::int64_t period_ns_;
  OverrunConfig config_;
  std::int64_t release_ns_;
  ScheduleCounters counters_;
  ScheduleFault fault_ = ScheduleFault::kNone;
};

// CLOCK_MONOTONIC, in ns.
std::int64_t monotonic_now_ns() noexcept;

class PeriodicSchedule {
 public:
  // Throws std::invalid_argument as ReleaseSchedule does.
  PeriodicSchedule(std::int64_t period_ns, const OverrunConfig& config = {});

  // The first release: now, or a given CLOCK_MONOTONIC time (which must not be in the past for
  // the first tick to be on time). Restarts the counters.
  void start() noexcept;
  void start(std::int64_t start_ns) noexcept;

  // Ends the current tick now, sleeps until the next release (absolute, resumed after signals)
  // and returns what ReleaseSchedule decided. noexcept, no heap.
  [[nodiscard]] ReleaseDecision wait_next() noexcept;

  const ReleaseSchedule& releases() const noexcept { return schedule_; }
  const ScheduleCounters& counters() const noexcept { return schedule_.counters(); }
  bool faulted() const noexcept { return schedule_.faulted(); }
  // Worst delay from a release to the sleep's return (the kernel's wake-up latency plus
  // preemption): a report, not a decision.
  std::int64_t worst_wakeup_latency_ns() const noexcept { return worst_wakeup_latency_ns_; }

 private:
  ReleaseSchedule schedule_;
  std::int64_t worst_wakeup_latency_ns_ = 0;
};

}  // namespace icub::hil
