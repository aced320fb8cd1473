#include "hil/runtime/realtime.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <malloc.h>
#include <new>
#include <ostream>
#include <pthread.h>
#include <sched.h>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <utility>

#include <sys/mman.h>

namespace icub::hil {
namespace {

std::string errno_text(int error) { return std::strerror(error); }

const char* policy_name(int policy) {
  switch (policy) {
    case SCHED_OTHER:
      return "SCHED_OTHER";
    case SCHED_FIFO:
      return "SCHED_FIFO";
    case SCHED_RR:
      return "SCHED_RR";
    case SCHED_BATCH:
      return "SCHED_BATCH";
    case SCHED_IDLE:
      return "SCHED_IDLE";
    default:
      return "unknown policy";
  }
}

std::size_t page_bytes() {
  const long page = ::sysconf(_SC_PAGESIZE);
  return page > 0 ? static_cast<std::size_t>(page) : 4096;
}

// Fails the step: a warning, or with `required` the exception. `consequence` is what the loop
// runs with instead ("continuing with pageable memory").
void fail(RealtimeStep& step, const RealtimeConfig& config, const std::string& diagnosis,
          const char* consequence) {
  if (config.required) throw std::runtime_error(diagnosis);
  step.status = StepStatus::kFailed;
  step.detail = diagnosis + "; " + consequence;
}

void ok(RealtimeStep& step, std::string detail) {
  step.status = StepStatus::kOk;
  step.detail = std::move(detail);
}

void lock_memory(const RealtimeConfig& config, RealtimeStep& step) {
  if (!config.lock_memory) return;
#if defined(ICUB_SANITIZED)
  fail(step, config,
       "mlockall(MCL_CURRENT | MCL_FUTURE) not attempted: a sanitizer build reserves terabytes of "
       "shadow memory, which cannot be locked; use a release build for real-time runs",
       "continuing with pageable memory");
#else
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    ok(step, "mlockall(MCL_CURRENT | MCL_FUTURE)");
    return;
  }
  const int error = errno;
  fail(step, config,
       "mlockall(MCL_CURRENT | MCL_FUTURE) failed (" + errno_text(error) +
           "): grant CAP_IPC_LOCK or raise RLIMIT_MEMLOCK (LimitMEMLOCK=infinity in the systemd "
           "unit, or memlock in /etc/security/limits.conf)",
       "continuing with pageable memory (page faults may delay ticks)");
#endif
}

// 16 KiB frames, each touched page by page; the value read after the recursive call keeps the
// compiler from turning the recursion into a loop that reuses one frame.
constexpr std::size_t kStackChunk_bytes = 16 * 1024;

[[gnu::noinline]] int touch_stack(std::size_t remaining_bytes, std::size_t page) {
  volatile unsigned char chunk[kStackChunk_bytes];
  for (std::size_t i = 0; i < kStackChunk_bytes; i += page) chunk[i] = 1;
  chunk[kStackChunk_bytes - 1] = 1;
  int below = 0;
  if (remaining_bytes > kStackChunk_bytes) {
    below = touch_stack(remaining_bytes - kStackChunk_bytes, page);
  }
  return below + chunk[0];
}

void prefault_stack(const RealtimeConfig& config, RealtimeStep& step) {
  if (config.prefault_stack_bytes == 0) return;
  // The stack left below this frame (it grows down from stack_addr + stack_size).
  pthread_attr_t attr;
  const int rc = ::pthread_getattr_np(::pthread_self(), &attr);
  if (rc != 0) {
    fail(step, config,
         "stack prefault not attempted: pthread_getattr_np failed (" + errno_text(rc) +
             "), so the stack's size is unknown; set prefault_stack_bytes = 0 to skip it",
         "continuing without a stack prefault");
    return;
  }
  void* stack_addr = nullptr;
  std::size_t stack_bytes = 0;
  ::pthread_attr_getstack(&attr, &stack_addr, &stack_bytes);
  ::pthread_attr_destroy(&attr);
  const auto low = reinterpret_cast<std::uintptr_t>(stack_addr);
  const auto here = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0));
  constexpr std::size_t kMargin_bytes = 64 * 1024;  // the frames above us and the guard's sake
  const std::size_t left_bytes = here > low ? here - low : 0;
  if (config.prefault_stack_bytes + kMargin_bytes > left_bytes) {
    fail(step, config,
         "stack prefault of " + std::to_string(config.prefault_stack_bytes) +
             " bytes not attempted: only " + std::to_string(left_bytes) +
             " bytes of this thread's stack are left; lower prefault_stack_bytes or give the "
             "thread a larger stack (ulimit -s, pthread_attr_setstacksize)",
         "continuing without a stack prefault");
    return;
  }
  (void)touch_stack(config.prefault_stack_bytes, page_bytes());
  ok(step, std::to_string(config.prefault_stack_bytes) + " bytes of stack touched");
}

void prefault_heap(const RealtimeConfig& config, RealtimeStep& step) {
  if (config.prefault_heap_bytes == 0) return;
  // mallopt returns 1 on success. Without these, free() would hand the pages back to the kernel
  // (trim) and large blocks would get fresh mmaps, each faulting again.
  if (::mallopt(M_TRIM_THRESHOLD, -1) != 1 || ::mallopt(M_MMAP_MAX, 0) != 1) {
    fail(step, config,
         "heap prefault not attempted: mallopt(M_TRIM_THRESHOLD / M_MMAP_MAX) refused (a "
         "sanitizer's or another allocator does not take glibc's options); set "
         "prefault_heap_bytes = 0 with that allocator",
         "continuing without a heap prefault");
    return;
  }
  auto* block = static_cast<unsigned char*>(std::malloc(config.prefault_heap_bytes));
  if (block == nullptr) {
    fail(step, config,
         "heap prefault: malloc(" + std::to_string(config.prefault_heap_bytes) +
             ") failed; lower prefault_heap_bytes",
         "continuing without a heap prefault");
    return;
  }
  volatile unsigned char* touch = block;
  const std::size_t page = page_bytes();
  for (std::size_t i = 0; i < config.prefault_heap_bytes; i += page) touch[i] = 1;
  std::free(block);
  ok(step, std::to_string(config.prefault_heap_bytes) +
               " bytes of heap touched, trimming and mmap off (mallopt)");
}

void set_scheduler(const RealtimeConfig& config, RealtimeStep& step) {
  if (config.priority == 0) return;
  sched_param param{};
  param.sched_priority = config.priority;
  const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param);
  const std::string what = "SCHED_FIFO priority " + std::to_string(config.priority);
  if (rc == 0) {
    ok(step, what);
    return;
  }
  std::string todo;
  if (rc == EPERM) {
    todo =
        "run with CAP_SYS_NICE or LimitRTPRIO=99 in the systemd unit (in a container: "
        "--cap-add=SYS_NICE)";
  } else if (rc == EINVAL) {
    todo = "SCHED_FIFO priorities are " + std::to_string(::sched_get_priority_min(SCHED_FIFO)) +
           ".." + std::to_string(::sched_get_priority_max(SCHED_FIFO)) +
           " (0 leaves the scheduler alone)";
  } else {
    todo = "check the kernel's real-time scheduling support";
  }
  int policy = SCHED_OTHER;
  sched_param current{};
  ::pthread_getschedparam(::pthread_self(), &policy, &current);
  const std::string consequence = std::string("continuing with ") + policy_name(policy);
  fail(step, config, what + " refused (" + errno_text(rc) + "): " + todo, consequence.c_str());
}

// "0-3,6": the CPUs in a set.
std::string cpu_list(const cpu_set_t& set) {
  std::string out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    int last = c;
    while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, &set)) ++last;
    if (!out.empty()) out += ",";
    out += last == c ? std::to_string(c) : std::to_string(c) + "-" + std::to_string(last);
    c = last;
  }
  return out.empty() ? "none" : out;
}

void set_affinity(const RealtimeConfig& config, RealtimeStep& step) {
  if (config.cpu == -1) return;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ::sched_getaffinity(0, sizeof allowed, &allowed);
  const long online = ::sysconf(_SC_NPROCESSORS_ONLN);
  const std::string todo = std::to_string(online) + " CPUs online and the thread may now run on " +
                           cpu_list(allowed) +
                           "; choose one of those, ideally isolated from other work (isolcpus=, "
                           "a cpuset)";
  constexpr int kMaxCpu = 1 << 16;
  if (config.cpu < 0 || config.cpu >= kMaxCpu) {
    fail(step, config,
         "pthread_setaffinity_np not attempted: cpu " + std::to_string(config.cpu) +
             " is not a CPU number (-1 leaves the affinity alone); " + todo,
         "continuing without pinning");
    return;
  }
  // A set sized for the CPU asked for (it may be beyond CPU_SETSIZE).
  const auto count = static_cast<std::size_t>(config.cpu) + 1;
  cpu_set_t* set = CPU_ALLOC(count);
  if (set == nullptr) throw std::bad_alloc();
  const std::size_t set_bytes = CPU_ALLOC_SIZE(count);
  CPU_ZERO_S(set_bytes, set);
  CPU_SET_S(static_cast<std::size_t>(config.cpu), set_bytes, set);
  const int rc = ::pthread_setaffinity_np(::pthread_self(), set_bytes, set);
  CPU_FREE(set);
  if (rc == 0) {
    ok(step, "pinned to CPU " + std::to_string(config.cpu));
    return;
  }
  fail(step, config,
       "pthread_setaffinity_np(CPU " + std::to_string(config.cpu) + ") refused (" + errno_text(rc) +
           "): " + todo,
       "continuing without pinning");
}

void read_back(RealtimeReport& report) {
  int policy = 0;
  sched_param param{};
  if (::pthread_getschedparam(::pthread_self(), &policy, &param) == 0) {
    report.scheduler_policy = policy;
    report.scheduler_priority = param.sched_priority;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::pthread_getaffinity_np(::pthread_self(), sizeof set, &set) == 0 && CPU_COUNT(&set) == 1) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) report.pinned_cpu = c;
    }
  }
}

}  // namespace

bool RealtimeReport::all_ok() const noexcept { return warnings() == 0; }

int RealtimeReport::warnings() const noexcept {
  int n = 0;
  for (const RealtimeStep* s :
       {&memory_lock, &stack_prefault, &heap_prefault, &scheduler, &affinity}) {
    if (s->status == StepStatus::kFailed) ++n;
  }
  return n;
}

RealtimeReport apply_realtime(const RealtimeConfig& config) {
  RealtimeReport report;
  lock_memory(config, report.memory_lock);  // first: MCL_FUTURE locks what the prefaults touch
  prefault_stack(config, report.stack_prefault);
  prefault_heap(config, report.heap_prefault);
  set_scheduler(config, report.scheduler);
  set_affinity(config, report.affinity);
  read_back(report);
  return report;
}

void print_realtime_report(std::ostream& out, const RealtimeReport& report) {
  const std::pair<const char*, const RealtimeStep*> steps[] = {
      {"memory lock", &report.memory_lock},
      {"stack prefault", &report.stack_prefault},
      {"heap prefault", &report.heap_prefault},
      {"scheduler", &report.scheduler},
      {"affinity", &report.affinity}};
  for (const auto& [name, step] : steps) {
    switch (step->status) {
      case StepStatus::kNotRequested:
        out << "realtime: " << name << ": not requested\n";
        break;
      case StepStatus::kOk:
        out << "realtime: " << name << ": ok (" << step->detail << ")\n";
        break;
      case StepStatus::kFailed:
        out << "realtime: WARNING: " << step->detail << "\n";
        break;
    }
  }
  out << "realtime: running with " << policy_name(report.scheduler_policy) << " priority "
      << report.scheduler_priority << ", "
      << (report.pinned_cpu >= 0 ? "on CPU " + std::to_string(report.pinned_cpu)
                                 : std::string("not pinned"))
      << "\n";
}

}  // namespace icub::hil
