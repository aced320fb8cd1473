// hil/runtime/realtime.hpp: whatever the machine permits (a container may run as root, a CI runner
// may not), the report agrees with the thread's actual scheduler, affinity and locked memory;
// refusals forced with an invalid priority, a CPU that does not exist and an oversized stack
// prefault warn with the call, the error and what to do, and throw the same text when required.
#include "hil/runtime/realtime.hpp"

#include <fstream>
#include <pthread.h>
#include <sched.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>

namespace icub::hil {
namespace {

#if defined(ICUB_SANITIZED)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// Puts the thread back as the test found it: SCHED_OTHER, its affinity, memory unlocked.
class ThreadRestorer {
 public:
  ThreadRestorer() {
    CPU_ZERO(&affinity_);
    ::pthread_getaffinity_np(::pthread_self(), sizeof affinity_, &affinity_);
  }
  ~ThreadRestorer() {
    sched_param normal{};
    ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
    ::pthread_setaffinity_np(::pthread_self(), sizeof affinity_, &affinity_);
    ::munlockall();
  }
  int first_cpu() const {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &affinity_)) return c;
    }
    return 0;
  }
  int count() const { return CPU_COUNT(&affinity_); }

 private:
  cpu_set_t affinity_;
};

// VmLck of /proc/self/status, in kB (-1 when absent).
long locked_kB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

RealtimeConfig nothing() {
  RealtimeConfig c;
  c.lock_memory = false;
  c.prefault_stack_bytes = 0;
  c.prefault_heap_bytes = 0;
  c.priority = 0;
  c.cpu = -1;
  return c;
}

TEST(Realtime, NothingRequestedChangesNothing) {
  const int policy_before = ::sched_getscheduler(0);
  const RealtimeReport r = apply_realtime(nothing());
  for (const RealtimeStep* s :
       {&r.memory_lock, &r.stack_prefault, &r.heap_prefault, &r.scheduler, &r.affinity}) {
    EXPECT_EQ(s->status, StepStatus::kNotRequested);
  }
  EXPECT_TRUE(r.all_ok());
  EXPECT_EQ(r.warnings(), 0);
  EXPECT_EQ(::sched_getscheduler(0), policy_before);
  EXPECT_EQ(r.scheduler_policy, policy_before);
}

TEST(Realtime, ReportAgreesWithTheThread) {
  const ThreadRestorer restore;
  RealtimeConfig c;
  c.lock_memory = !kSanitized;  // a sanitizer's shadow memory cannot be locked
  c.prefault_heap_bytes = kSanitized ? 0 : 1 << 20;
  c.priority = 10;
  c.cpu = restore.first_cpu();
  const RealtimeReport r = apply_realtime(c);

  EXPECT_EQ(r.scheduler_policy, ::sched_getscheduler(0));
  sched_param param{};
  ASSERT_EQ(::sched_getparam(0, &param), 0);
  EXPECT_EQ(r.scheduler_priority, param.sched_priority);
  if (r.scheduler.status == StepStatus::kOk) {
    EXPECT_EQ(r.scheduler_policy, SCHED_FIFO);
    EXPECT_EQ(r.scheduler_priority, 10);
  } else {
    ASSERT_EQ(r.scheduler.status, StepStatus::kFailed);
    EXPECT_NE(r.scheduler_policy, SCHED_FIFO);
    EXPECT_TRUE(contains(r.scheduler.detail, "SCHED_FIFO priority 10 refused ("))
        << r.scheduler.detail;
  }

  if (r.affinity.status == StepStatus::kOk) {
    EXPECT_EQ(r.pinned_cpu, c.cpu);
    EXPECT_EQ(::sched_getcpu(), c.cpu);
  } else {
    EXPECT_EQ(r.affinity.status, StepStatus::kFailed);
    EXPECT_TRUE(contains(r.affinity.detail, "pthread_setaffinity_np")) << r.affinity.detail;
  }

  if (kSanitized) {
    EXPECT_EQ(r.memory_lock.status, StepStatus::kNotRequested);
  } else if (r.memory_lock.status == StepStatus::kOk) {
    EXPECT_GT(locked_kB(), 0) << "mlockall reported ok but /proc/self/status shows nothing locked";
  } else {
    EXPECT_EQ(r.memory_lock.status, StepStatus::kFailed);
    EXPECT_TRUE(contains(r.memory_lock.detail, "mlockall(MCL_CURRENT | MCL_FUTURE) failed ("));
    EXPECT_TRUE(contains(r.memory_lock.detail, "LimitMEMLOCK")) << r.memory_lock.detail;
  }
  // 512 KiB of the main thread's stack (8 MiB by default) is always available.
  EXPECT_EQ(r.stack_prefault.status, StepStatus::kOk) << r.stack_prefault.detail;
  if (!kSanitized) {
    EXPECT_EQ(r.heap_prefault.status, StepStatus::kOk) << r.heap_prefault.detail;
  }

  int failed = 0;
  for (const RealtimeStep* s :
       {&r.memory_lock, &r.stack_prefault, &r.heap_prefault, &r.scheduler, &r.affinity}) {
    if (s->status == StepStatus::kFailed) ++failed;
  }
  EXPECT_EQ(r.warnings(), failed);
  EXPECT_EQ(r.all_ok(), failed == 0);

  std::ostringstream printed;
  print_realtime_report(printed, r);
  const std::string text = printed.str();
  EXPECT_TRUE(contains(text, "realtime: stack prefault: ok (524288 bytes of stack touched)"))
      << text;
  EXPECT_TRUE(contains(text, r.scheduler.status == StepStatus::kOk
                                 ? "realtime: running with SCHED_FIFO priority 10"
                                 : "realtime: WARNING: SCHED_FIFO priority 10 refused"))
      << text;
}

TEST(Realtime, AnInvalidPriorityWarnsAndLeavesTheScheduler) {
  const ThreadRestorer restore;
  RealtimeConfig c = nothing();
  c.priority = 1000;
  const RealtimeReport r = apply_realtime(c);
  ASSERT_EQ(r.scheduler.status, StepStatus::kFailed);
  EXPECT_TRUE(contains(r.scheduler.detail, "SCHED_FIFO priority 1000 refused (Invalid argument)"))
      << r.scheduler.detail;
  EXPECT_TRUE(contains(r.scheduler.detail, "priorities are 1..99")) << r.scheduler.detail;
  EXPECT_TRUE(contains(r.scheduler.detail, "continuing with")) << r.scheduler.detail;
  EXPECT_EQ(r.warnings(), 1);
  EXPECT_FALSE(r.all_ok());
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(r.scheduler_policy, SCHED_OTHER);

  std::ostringstream printed;
  print_realtime_report(printed, r);
  EXPECT_TRUE(contains(printed.str(), "realtime: WARNING: SCHED_FIFO priority 1000 refused"));
  EXPECT_TRUE(contains(printed.str(), "realtime: memory lock: not requested"));
}

TEST(Realtime, AnAbsentCpuWarnsAndLeavesTheAffinity) {
  const ThreadRestorer restore;
  cpu_set_t before;
  CPU_ZERO(&before);
  ASSERT_EQ(::pthread_getaffinity_np(::pthread_self(), sizeof before, &before), 0);
  RealtimeConfig c = nothing();
  c.cpu = 4096;
  const RealtimeReport r = apply_realtime(c);
  ASSERT_EQ(r.affinity.status, StepStatus::kFailed);
  EXPECT_TRUE(
      contains(r.affinity.detail, "pthread_setaffinity_np(CPU 4096) refused (Invalid argument)"))
      << r.affinity.detail;
  EXPECT_TRUE(contains(r.affinity.detail, "CPUs online and the thread may now run on "))
      << r.affinity.detail;
  cpu_set_t after;
  CPU_ZERO(&after);
  ASSERT_EQ(::pthread_getaffinity_np(::pthread_self(), sizeof after, &after), 0);
  EXPECT_TRUE(CPU_EQUAL(&before, &after));
  EXPECT_EQ(r.pinned_cpu, restore.count() == 1 ? restore.first_cpu() : -1);

  c.cpu = -5;
  const RealtimeReport negative = apply_realtime(c);
  ASSERT_EQ(negative.affinity.status, StepStatus::kFailed);
  EXPECT_TRUE(contains(negative.affinity.detail, "cpu -5 is not a CPU number"))
      << negative.affinity.detail;
}

// Without the privileges (a child with RLIMIT_RTPRIO and RLIMIT_MEMLOCK at 0, and as nobody when
// started as root, which drops the capabilities): the refusals that users meet, with the fix.
TEST(Realtime, UnprivilegedRefusalsSayWhatToDo) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const rlimit zero{0, 0};
    if (::setrlimit(RLIMIT_RTPRIO, &zero) != 0 || ::setrlimit(RLIMIT_MEMLOCK, &zero) != 0) {
      ::_exit(10);
    }
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(77);
    RealtimeConfig c = nothing();
    c.lock_memory = true;
    c.priority = 80;
    const RealtimeReport r = apply_realtime(c);
    if (r.scheduler.status != StepStatus::kFailed) ::_exit(11);
    if (!contains(r.scheduler.detail,
                  "SCHED_FIFO priority 80 refused (Operation not permitted): run with "
                  "CAP_SYS_NICE or LimitRTPRIO=99 in the systemd unit")) {
      ::_exit(12);
    }
    if (!contains(r.scheduler.detail, "; continuing with SCHED_OTHER")) ::_exit(13);
    if (r.scheduler_policy != SCHED_OTHER || ::sched_getscheduler(0) != SCHED_OTHER) ::_exit(14);
    if (r.memory_lock.status != StepStatus::kFailed) ::_exit(15);
    if (!kSanitized && !contains(r.memory_lock.detail, "CAP_IPC_LOCK")) ::_exit(16);
    c.required = true;
    try {
      (void)apply_realtime(c);  // must throw: the report is never made
      ::_exit(17);
    } catch (const std::runtime_error&) {
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "root, but cannot become nobody";
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "the child's check number " << WEXITSTATUS(status) << " failed (see the test's source)";
}

TEST(Realtime, AStackPrefaultBeyondTheStackWarnsInsteadOfCrashing) {
  RealtimeConfig c = nothing();
  c.prefault_stack_bytes = std::size_t{1} << 40;
  const RealtimeReport r = apply_realtime(c);
  ASSERT_EQ(r.stack_prefault.status, StepStatus::kFailed);
  EXPECT_TRUE(contains(r.stack_prefault.detail, "bytes of this thread's stack are left"))
      << r.stack_prefault.detail;
  EXPECT_TRUE(contains(r.stack_prefault.detail, "lower prefault_stack_bytes"));
}

TEST(Realtime, RequiredThrowsTheWarningsText) {
  const ThreadRestorer restore;
  RealtimeConfig c = nothing();
  c.required = true;
  c.priority = 1000;
  try {
    (void)apply_realtime(c);  // must throw: the report is never made
    ADD_FAILURE() << "an invalid priority was accepted in strict mode";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(contains(what, "SCHED_FIFO priority 1000 refused (Invalid argument)")) << what;
    EXPECT_FALSE(contains(what, "continuing")) << what;
  }
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);

  c.priority = 0;
  c.cpu = 4096;
  EXPECT_THROW((void)apply_realtime(c), std::runtime_error);
  c.cpu = -1;
  EXPECT_NO_THROW((void)apply_realtime(c)) << "nothing requested: nothing to refuse";
}

TEST(Realtime, SanitizedBuildsDoNotLockMemory) {
  if (!kSanitized) GTEST_SKIP() << "release builds lock memory when permitted";
  RealtimeConfig c = nothing();
  c.lock_memory = true;
  const RealtimeReport r = apply_realtime(c);
  ASSERT_EQ(r.memory_lock.status, StepStatus::kFailed);
  EXPECT_TRUE(contains(r.memory_lock.detail, "sanitizer")) << r.memory_lock.detail;
}

}  // namespace
}  // namespace icub::hil
