// Activate-time set-up of the calling thread for the control loop (docs/design.md, real-time
// rules): lock the process's memory, prefault the stack (and optionally the heap) so that no page
// fault lands in a tick, SCHED_FIFO priority and CPU affinity. Each step's outcome goes into the
// report; a step the system refuses is a warning that names the call, the error and what to do,
// unless the configuration says the real-time set-up is required (the robot's strict mode): then
// the first refusal throws std::runtime_error with that text (steps already applied stay applied).
//
//   const RealtimeReport report = apply_realtime(RealtimeConfig{.priority = 80, .cpu = 3});
//   print_realtime_report(std::cerr, report);
//
// Call it from the thread that runs the loop, after configure (so what configure allocated is
// locked too) and after starting helper threads (they would inherit priority and affinity).
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>

#include "control/config_fields.hpp"

namespace icub::hil {

struct RealtimeConfig {
  bool lock_memory = true;                        // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 512 * 1024;  // touched once; 0: none
  // Allocated, touched and freed with trimming and mmap off (mallopt), so that later allocations
  // are served from resident pages; 0: none (and malloc's behaviour is left alone).
  std::size_t prefault_heap_bytes = 0;
  int priority = 80;      // SCHED_FIFO priority (1..99); 0: leave the scheduler alone
  int cpu = -1;           // pin the thread to this CPU; -1: leave the affinity alone
  bool required = false;  // a refused step throws instead of warning
};

template <class V>
void visit(V& v, RealtimeConfig& c) {
  using namespace config;
  v.flag("lock_memory", c.lock_memory, "mlockall(MCL_CURRENT | MCL_FUTURE)");
  v.integer("prefault_stack_bytes", c.prefault_stack_bytes, "bytes of stack touched once (0: none)",
            at_least(0, 1LL << 30));
  v.integer("prefault_heap_bytes", c.prefault_heap_bytes,
            "bytes of heap made resident up front (0: none)", at_least(0, 1LL << 34));
  v.integer("priority", c.priority, "SCHED_FIFO priority (0: leave the scheduler alone)",
            at_least(0, 99));
  v.integer("cpu", c.cpu, "pin the control thread to this CPU (-1: leave the affinity alone)",
            at_least(-1, 4095));
  v.flag("required", c.required, "a refused real-time step is an error instead of a warning");
}

enum class StepStatus {
  kNotRequested,  // the configuration asked for nothing
  kOk,
  kFailed,  // detail says why and what to do
};

struct RealtimeStep {
  StepStatus status = StepStatus::kNotRequested;
  std::string detail;  // what was done, or the warning
};

struct RealtimeReport {
  RealtimeStep memory_lock;
  RealtimeStep stack_prefault;
  RealtimeStep heap_prefault;
  RealtimeStep scheduler;
  RealtimeStep affinity;
  // Read back from the thread after the steps (pthread_getschedparam): what it runs with.
  int scheduler_policy = 0;  // SCHED_OTHER, SCHED_FIFO, ...
  int scheduler_priority = 0;
  int pinned_cpu = -1;  // the only CPU the thread may run on, or -1 when it may run on several

  bool all_ok() const noexcept;   // no step failed
  int warnings() const noexcept;  // steps that failed
};

[[nodiscard]] RealtimeReport apply_realtime(const RealtimeConfig& config);

// One line per step: "realtime: <step>: ok (<detail>)" or "realtime: WARNING: <detail>".
void print_realtime_report(std::ostream& out, const RealtimeReport& report);

}  // namespace icub::hil
