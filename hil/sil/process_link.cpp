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

namespace {
constexpr std::uint64_t kStatusMagic = 0x69437562534c3031ULL;  // "iCubSL01"
}

struct SilStatusSegment::Block {
  std::atomic<std::uint64_t> magic{0};
  std::atomic<std::int64_t> start_ns{0};  // 0 until published
  std::atomic<double> t0_s{0.0};
  std::atomic<std::int64_t> period_ns{0};
  std::atomic<std::uint32_t> node_state{0}, phase{0}, faults{0}, clamped{0};
  std::atomic<double> target_x{0.0}, target_y{0.0}, cp_x{0.0}, cp_y{0.0};
  std::atomic<std::int64_t> cycles{0};
  std::atomic<double> plant_time_s{0.0};
  std::atomic<std::uint32_t> verdict{0};
  std::atomic<std::uint32_t> controller_done{0};
};
static_assert(std::atomic<double>::is_always_lock_free,
              "the status channel needs lock-free doubles");

SilStatusSegment::SilStatusSegment(const std::string& session, bool create, double wait_s)
    : name_("/" + session + "-status"), owner_(create) {
  if (session.empty() || session.find('/') != std::string::npos) {
    throw std::runtime_error("--session '" + session +
                             "': a session name is one word without '/' (it names the shared "
                             "memory segments /<session>-...)");
  }
  int fd = -1;
  if (create) {
    ::shm_unlink(name_.c_str());
    fd = ::shm_open(name_.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
    if (fd < 0) throw std::runtime_error(name_ + ": shm_open failed: " + std::strerror(errno));
    if (::ftruncate(fd, sizeof(Block)) != 0) {
      const int e = errno;
      ::close(fd);
      ::shm_unlink(name_.c_str());
      throw std::runtime_error(name_ + ": ftruncate failed: " + std::strerror(e));
    }
  } else {
    const std::int64_t until = monotonic_now_ns() + static_cast<std::int64_t>(wait_s * 1e9);
    for (;;) {
      fd = ::shm_open(name_.c_str(), O_RDWR, 0);
      if (fd >= 0) {
        struct stat st {};
        if (::fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) == sizeof(Block)) {
          break;
        }
        ::close(fd);
        fd = -1;
      }
      if (monotonic_now_ns() > until) {
        throw std::runtime_error(name_ +
                                 ": no SIL plant's status segment (start `icub-sil sil-plant "
                                 "--session <same>` first, or run `icub-sil sil`)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  void* p = ::mmap(nullptr, sizeof(Block), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) throw std::runtime_error(name_ + ": mmap failed: " + std::strerror(errno));
  if (create) {
    block_ = new (p) Block;
    block_->magic.store(kStatusMagic, std::memory_order_release);
  } else {
    block_ = static_cast<Block*>(p);
    const std::int64_t until = monotonic_now_ns() + static_cast<std::int64_t>(wait_s * 1e9);
    while (block_->magic.load(std::memory_order_acquire) != kStatusMagic) {
      if (monotonic_now_ns() > until) {
        ::munmap(block_, sizeof(Block));
        block_ = nullptr;
        throw std::runtime_error(name_ + ": not a status segment of this build");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
}

SilStatusSegment::~SilStatusSegment() {
  if (block_ == nullptr) return;
  ::munmap(block_, sizeof(Block));
  if (owner_) ::shm_unlink(name_.c_str());
}

void SilStatusSegment::publish_start(std::int64_t start_ns, double t0_s,
                                     std::int64_t period_ns) noexcept {
  block_->t0_s.store(t0_s, std::memory_order_relaxed);
  block_->period_ns.store(period_ns, std::memory_order_relaxed);
  block_->start_ns.store(start_ns, std::memory_order_release);
}

bool SilStatusSegment::wait_start(double wait_s, std::int64_t& start_ns, double& t0_s,
                                  std::int64_t& period_ns) const noexcept {
  const std::int64_t until = monotonic_now_ns() + static_cast<std::int64_t>(wait_s * 1e9);
  while ((start_ns = block_->start_ns.load(std::memory_order_acquire)) == 0) {
    if (monotonic_now_ns() > until) return false;
    sleep_until_ns(monotonic_now_ns() + 5'000'000);
  }
  t0_s = block_->t0_s.load(std::memory_order_relaxed);
  period_ns = block_->period_ns.load(std::memory_order_relaxed);
  return true;
}

void SilStatusSegment::publish_status(const ControllerStatus& s) noexcept {
  Block& b = *block_;
  b.node_state.store(s.node_state, std::memory_order_relaxed);
  b.faults.store(s.faults, std::memory_order_relaxed);
  b.clamped.store(s.step_clamped, std::memory_order_relaxed);
  b.target_x.store(s.step_target_xy[0], std::memory_order_relaxed);
  b.target_y.store(s.step_target_xy[1], std::memory_order_relaxed);
  b.cp_x.store(s.capture_point_xy[0], std::memory_order_relaxed);
  b.cp_y.store(s.capture_point_xy[1], std::memory_order_relaxed);
  b.cycles.store(s.cycles, std::memory_order_relaxed);
  b.phase.store(s.phase, std::memory_order_release);  // last
}

ControllerStatus SilStatusSegment::status() const noexcept {
  const Block& b = *block_;
  ControllerStatus s;
  s.phase = b.phase.load(std::memory_order_acquire);
  s.node_state = b.node_state.load(std::memory_order_relaxed);
  s.faults = b.faults.load(std::memory_order_relaxed);
  s.step_clamped = b.clamped.load(std::memory_order_relaxed);
  s.step_target_xy[0] = b.target_x.load(std::memory_order_relaxed);
  s.step_target_xy[1] = b.target_y.load(std::memory_order_relaxed);
  s.capture_point_xy[0] = b.cp_x.load(std::memory_order_relaxed);
  s.capture_point_xy[1] = b.cp_y.load(std::memory_order_relaxed);
  s.cycles = b.cycles.load(std::memory_order_relaxed);
  return s;
}

void SilStatusSegment::publish_plant_time(double t_s) noexcept {
  block_->plant_time_s.store(t_s, std::memory_order_release);
}
double SilStatusSegment::plant_time() const noexcept {
  return block_->plant_time_s.load(std::memory_order_acquire);
}

void SilStatusSegment::set_verdict(PlantVerdict v) noexcept {
  block_->verdict.store(static_cast<std::uint32_t>(v), std::memory_order_release);
}
PlantVerdict SilStatusSegment::verdict() const noexcept {
  return static_cast<PlantVerdict>(block_->verdict.load(std::memory_order_acquire));
}
void SilStatusSegment::set_controller_done() noexcept {
  block_->controller_done.store(1, std::memory_order_release);
}
bool SilStatusSegment::controller_done() const noexcept {
  return block_->controller_done.load(std::memory_order_acquire) != 0;
}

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
