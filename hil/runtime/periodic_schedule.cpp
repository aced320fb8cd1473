#include "hil/runtime/periodic_schedule.hpp"

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <string>
#include <time.h>

namespace icub::hil {

const char* describe(ScheduleFault fault) noexcept {
  switch (fault) {
    case ScheduleFault::kNone:
      return "no fault";
    case ScheduleFault::kConsecutiveOverruns:
      return "too many consecutive overruns";
    case ScheduleFault::kHardDeadline:
      return "a tick ended after its hard deadline";
  }
  return "unknown fault";
}

ReleaseSchedule::ReleaseSchedule(std::int64_t start_ns, std::int64_t period_ns,
                                 const OverrunConfig& config)
    : start_ns_(start_ns), period_ns_(period_ns), config_(config), release_ns_(start_ns) {
  if (period_ns <= 0) {
    throw std::invalid_argument("periodic schedule: period_ns = " + std::to_string(period_ns) +
                                " must be positive (1 ms = 1000000)");
  }
  if (config.max_consecutive_overruns < 0) {
    throw std::invalid_argument("periodic schedule: max_consecutive_overruns = " +
                                std::to_string(config.max_consecutive_overruns) +
                                " must be >= 0 (0: the first overrun faults under kStrict)");
  }
  if (config.hard_deadline_ns < 0) {
    throw std::invalid_argument(
        "periodic schedule: hard_deadline_ns = " + std::to_string(config.hard_deadline_ns) +
        " must be >= 0 (0: no hard deadline)");
  }
  counters_.releases = 1;
}

void ReleaseSchedule::restart(std::int64_t start_ns) noexcept {
  start_ns_ = start_ns;
  release_ns_ = start_ns;
  counters_ = {};
  counters_.releases = 1;
  fault_ = ScheduleFault::kNone;
}

ReleaseDecision ReleaseSchedule::on_tick_end(std::int64_t now_ns) noexcept {
  ReleaseDecision d;
  const std::int64_t next_ns = release_ns_ + period_ns_;
  d.tick_ns = now_ns - release_ns_;
  if (now_ns > next_ns) {
    // Releases next_ns, next_ns + period, ... before now_ns are skipped; the next tick starts at
    // the first one at or after now_ns.
    d.overrun = true;
    d.lateness_ns = now_ns - next_ns;
    d.missed_periods = (d.lateness_ns + period_ns_ - 1) / period_ns_;
    d.release_ns = next_ns + d.missed_periods * period_ns_;
    ++counters_.overruns;
    counters_.missed_periods += d.missed_periods;
    counters_.worst_lateness_ns = std::max(counters_.worst_lateness_ns, d.lateness_ns);
    ++counters_.consecutive_overruns;
  } else {
    d.release_ns = next_ns;
    counters_.consecutive_overruns = 0;
  }
  counters_.worst_tick_ns = std::max(counters_.worst_tick_ns, d.tick_ns);
  if (config_.hard_deadline_ns > 0 && d.tick_ns > config_.hard_deadline_ns) {
    d.deadline_miss = true;
    ++counters_.deadline_misses;
  }
  if (config_.policy == OverrunPolicy::kStrict) {
    ScheduleFault now_fault = ScheduleFault::kNone;
    if (counters_.consecutive_overruns > config_.max_consecutive_overruns) {
      now_fault = ScheduleFault::kConsecutiveOverruns;
    } else if (d.deadline_miss) {
      now_fault = ScheduleFault::kHardDeadline;
    }
    if (now_fault != ScheduleFault::kNone) {
      d.fault = true;
      if (fault_ == ScheduleFault::kNone) fault_ = now_fault;
    }
  }
  release_ns_ = d.release_ns;
  ++counters_.releases;
  return d;
}

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

PeriodicSchedule::PeriodicSchedule(std::int64_t period_ns, const OverrunConfig& config)
    : schedule_(monotonic_now_ns(), period_ns, config) {}

void PeriodicSchedule::start() noexcept { start(monotonic_now_ns()); }

void PeriodicSchedule::start(std::int64_t start_ns) noexcept {
  schedule_.restart(start_ns);
  worst_wakeup_latency_ns_ = 0;
}

ReleaseDecision PeriodicSchedule::wait_next() noexcept {
  const ReleaseDecision d = schedule_.on_tick_end(monotonic_now_ns());
  timespec release{};
  release.tv_sec = static_cast<time_t>(d.release_ns / 1'000'000'000);
  release.tv_nsec = static_cast<long>(d.release_ns % 1'000'000'000);
  // clock_nanosleep returns the error (not errno); EINTR: a signal handler ran, sleep on.
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &release, nullptr) == EINTR) {
  }
  worst_wakeup_latency_ns_ = std::max(worst_wakeup_latency_ns_, monotonic_now_ns() - d.release_ns);
  return d;
}

}  // namespace icub::hil
