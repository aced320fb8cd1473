#include "hil/runtime/stop_signal.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <signal.h>
#include <stdexcept>
#include <string>
#include <utility>

namespace icub::hil {
namespace {

static_assert(std::atomic<int>::is_always_lock_free, "a signal handler needs a lock-free atomic");
std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int signal_number) {
  int none = 0;  // keep the first signal
  g_stop_signal.compare_exchange_strong(none, signal_number, std::memory_order_relaxed);
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  for (const auto& [number, name] : {std::pair{SIGINT, "SIGINT"}, std::pair{SIGTERM, "SIGTERM"}}) {
    if (::sigaction(number, &action, nullptr) != 0) {
      throw std::runtime_error(std::string("install_stop_handlers: sigaction(") + name +
                               ") failed (" + std::strerror(errno) + ")");
    }
  }
}

bool stop_requested() noexcept { return g_stop_signal.load(std::memory_order_relaxed) != 0; }

int stop_signal() noexcept { return g_stop_signal.load(std::memory_order_relaxed); }

void reset_stop_request() noexcept { g_stop_signal.store(0, std::memory_order_relaxed); }

}  // namespace icub::hil
