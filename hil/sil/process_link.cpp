#include "hil/sil/process_link.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <new>
#include <poll.h>
#include <stdexcept>
#include <thread>
#include <unistd.h>

#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include "hil/runtime/periodic_schedule.hpp"

namespace icub::hil {

bool LockstepChannel::send(const void* message, std::size_t bytes) noexcept {
  const auto* p = static_cast<const char*>(message);
  while (bytes > 0) {
    const ssize_t n = ::send(fd_, p, bytes, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = "the peer closed the lockstep channel";
      return false;
    }
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

bool LockstepChannel::receive(void* message, std::size_t bytes, int timeout_ms) noexcept {
  auto* p = static_cast<char*>(message);
  while (bytes > 0) {
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) {
      error_ = "timed out waiting for the peer on the lockstep channel";
      return false;
    }
    const ssize_t n = ::recv(fd_, p, bytes, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = "the peer closed the lockstep channel";
      return false;
    }
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

int CountingTransport::send(std::span<const firmware_if::CanFrame> frames) noexcept {
  const int n = inner_->send(frames);
  sent_ += static_cast<std::uint64_t>(n);
  return n;
}

int CountingTransport::receive(std::span<firmware_if::CanFrame> out) noexcept {
  std::size_t k = 0;
  while (k < out.size() && count_ > 0) {
    out[k++] = kept_[head_];
    head_ = (head_ + 1) % kKeep;
    --count_;
  }
  if (k < out.size()) {
    const int n = inner_->receive(out.subspan(k));
    received_ += static_cast<std::uint64_t>(n);
    k += static_cast<std::size_t>(n);
  }
  return static_cast<int>(k);
}

bool CountingTransport::wait_received(std::uint64_t total, int timeout_ms) noexcept {
  const std::int64_t until = monotonic_now_ns() + std::int64_t{timeout_ms} * 1'000'000;
  for (;;) {
    while (received_ < total && count_ < kKeep) {
      firmware_if::CanFrame f;
      if (inner_->receive({&f, 1}) != 1) break;
      kept_[(head_ + count_) % kKeep] = f;
      ++count_;
      ++received_;
    }
    if (received_ >= total) return true;
    const std::int64_t left_ms = (until - monotonic_now_ns()) / 1'000'000;
    if (left_ms <= 0 || count_ >= kKeep || fd_ < 0) return false;
    pollfd pfd{fd_, POLLIN, 0};
    ::poll(&pfd, 1, static_cast<int>(left_ms));
  }
}

void sleep_until_ns(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace icub::hil
