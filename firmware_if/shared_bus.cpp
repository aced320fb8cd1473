#include "firmware_if/shared_bus.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <new>
#include <stdexcept>
#include <unistd.h>

#include <sys/mman.h>
#include <sys/stat.h>

namespace icub::firmware_if {

namespace {
constexpr std::uint64_t kMagic = 0x69437562427573ULL;  // "iCubBus"
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kNameBytes = 32;
}  // namespace

struct SharedBusLayout {
  std::uint64_t magic = 0;
  std::uint32_t version = 0;
  std::uint32_t remotes = 0;
  char names[kSharedBusMaxRemotes][kNameBytes] = {};
  SharedFrameRing to_host[kSharedBusMaxRemotes];    // a remote's sends
  SharedFrameRing to_remote[kSharedBusMaxRemotes];  // what reaches a remote
};

bool SharedFrameRing::push(const CanFrame& f) noexcept {
  const std::uint64_t h = head.load(std::memory_order_relaxed);
  if (h - tail.load(std::memory_order_acquire) >= kSharedRingFrames) {
    dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  frames[h % kSharedRingFrames] = f;
  head.store(h + 1, std::memory_order_release);
  return true;
}

bool SharedFrameRing::pop(CanFrame& f) noexcept {
  const std::uint64_t t = tail.load(std::memory_order_relaxed);
  if (t == head.load(std::memory_order_acquire)) return false;
  f = frames[t % kSharedRingFrames];
  tail.store(t + 1, std::memory_order_release);
  return true;
}

SharedBusHost::SharedBusHost(const std::string& name, const VirtualBusConfig& config,
                             const std::vector<std::string>& remotes)
    : name_(name), bus_(config) {
  if (name.size() < 2 || name[0] != '/' || name.find('/', 1) != std::string::npos) {
    throw std::runtime_error(name +
                             ": a shared bus is named like \"/icub-left_hip\" (one leading slash)");
  }
  if (remotes.empty() || remotes.size() > static_cast<std::size_t>(kSharedBusMaxRemotes)) {
    throw std::runtime_error(name + ": 1 to " + std::to_string(kSharedBusMaxRemotes) +
                             " remote nodes expected");
  }
  ::shm_unlink(name.c_str());  // a segment left by a crashed run
  const int fd = ::shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  if (fd < 0) throw std::runtime_error(name + ": shm_open failed: " + std::strerror(errno));
  bytes_ = sizeof(SharedBusLayout);
  if (::ftruncate(fd, static_cast<off_t>(bytes_)) != 0) {
    const int e = errno;
    ::close(fd);
    ::shm_unlink(name.c_str());
    throw std::runtime_error(name + ": ftruncate failed: " + std::strerror(e));
  }
  void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    ::shm_unlink(name.c_str());
    throw std::runtime_error(name + ": mmap failed: " + std::strerror(errno));
  }
  shm_ = new (p) SharedBusLayout;
  for (std::size_t i = 0; i < remotes.size(); ++i) {
    if (remotes[i].empty() || remotes[i].size() >= kNameBytes) {
      throw std::runtime_error(name + ": remote name '" + remotes[i] +
                               "' must have 1 to 31 characters");
    }
    std::memcpy(shm_->names[i], remotes[i].c_str(), remotes[i].size() + 1);
    nodes_.push_back(bus_.attach(remotes[i]));
  }
  shm_->remotes = static_cast<std::uint32_t>(remotes.size());
  shm_->version = kVersion;
  std::atomic_thread_fence(std::memory_order_release);
  shm_->magic = kMagic;  // last: a remote attaching early sees an incomplete segment as invalid
}

SharedBusHost::~SharedBusHost() {
  if (shm_ != nullptr) {
    shm_->~SharedBusLayout();
    ::munmap(shm_, bytes_);
    ::shm_unlink(name_.c_str());
  }
}

void SharedBusHost::pump(std::int64_t now_ns) noexcept {
  // What the remotes queued since the last pump is queued now (it contends at this instant).
  bus_.advance_to(now_ns);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    CanFrame f;
    // A full transmit queue counts the frame in the node's tx_dropped.
    while (shm_->to_host[i].pop(f)) (void)bus_.enqueue(nodes_[i], f);
  }
  bus_.advance_to(now_ns);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (;;) {
      const int n = bus_.receive(nodes_[i], scratch_);
      // A full ring counts the frame in its dropped (the remote's rx_dropped).
      for (int k = 0; k < n; ++k) {
        (void)shm_->to_remote[i].push(scratch_[static_cast<std::size_t>(k)]);
      }
      if (n < static_cast<int>(scratch_.size())) break;
    }
  }
}

std::uint64_t SharedBusHost::remote_rx_dropped(int remote) const noexcept {
  return shm_->to_remote[remote].dropped.load(std::memory_order_relaxed);
}

SharedBusPort::SharedBusPort(const std::string& name, const std::string& node) {
  const int fd = ::shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) {
    if (errno == ENOENT) {
      throw std::runtime_error(name +
                               ": no such shared bus (start the process that owns it first)");
    }
    throw std::runtime_error(name + ": shm_open failed: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || static_cast<std::size_t>(st.st_size) != sizeof(SharedBusLayout)) {
    ::close(fd);
    throw std::runtime_error(name + ": not a shared bus of this build (size " +
                             std::to_string(st.st_size) + ", expected " +
                             std::to_string(sizeof(SharedBusLayout)) + ")");
  }
  bytes_ = sizeof(SharedBusLayout);
  map_ = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    throw std::runtime_error(name + ": mmap failed: " + std::strerror(errno));
  }
  auto* layout = static_cast<SharedBusLayout*>(map_);
  std::atomic_thread_fence(std::memory_order_acquire);
  if (layout->magic != kMagic || layout->version != kVersion) {
    ::munmap(map_, bytes_);
    map_ = nullptr;
    throw std::runtime_error(name + ": not a ready shared bus of version " +
                             std::to_string(kVersion));
  }
  std::string offered;
  for (std::uint32_t i = 0; i < layout->remotes; ++i) {
    if (node == layout->names[i]) {
      tx_ = &layout->to_host[i];
      rx_ = &layout->to_remote[i];
      return;
    }
    offered += (offered.empty() ? "" : ", ") + std::string(layout->names[i]);
  }
  ::munmap(map_, bytes_);
  map_ = nullptr;
  throw std::runtime_error(name + ": no remote node '" + node + "' (the bus offers: " + offered +
                           ")");
}

SharedBusPort::~SharedBusPort() {
  if (map_ != nullptr) ::munmap(map_, bytes_);
}

int SharedBusPort::send(std::span<const CanFrame> frames) noexcept {
  int k = 0;
  for (const CanFrame& f : frames) k += tx_->push(f) ? 1 : 0;
  status_.sent += static_cast<std::uint64_t>(k);
  status_.tx_dropped += frames.size() - static_cast<std::size_t>(k);
  return k;
}

int SharedBusPort::receive(std::span<CanFrame> out) noexcept {
  int k = 0;
  while (k < static_cast<int>(out.size()) && rx_->pop(out[static_cast<std::size_t>(k)])) ++k;
  status_.received += static_cast<std::uint64_t>(k);
  return k;
}

TransportStatus SharedBusPort::status() const noexcept {
  TransportStatus s = status_;
  s.rx_dropped = rx_->dropped.load(std::memory_order_relaxed);
  return s;
}

}  // namespace icub::firmware_if
