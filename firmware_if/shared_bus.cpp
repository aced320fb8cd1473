#include "firmware_if/shared_bus.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>

namespace icub::firmware_if {

namespace {
constexpr std::uint64_t kMagic = 0x6943756242757302ULL;  // "iCubBus", version 2
constexpr std::uint64_t kMask = kSharedRingFrames - 1;
}  // namespace

std::string describe(const RingFaultInfo& f) {
  const std::string mine = std::to_string(f.mine), theirs = std::to_string(f.theirs);
  switch (f.fault) {
    case RingFault::kNone:
      return "";
    case RingFault::kOwnIndexChanged:
      return "its own index " + mine + " was overwritten with " + theirs + " by another writer";
    case RingFault::kOutOfRange:
      return "the other side's index " + theirs + " is not within " +
             std::to_string(kSharedRingFrames) + " frames of this side's " + mine;
    case RingFault::kSequence:
      return "frame " + mine + " carries the sequence number " + theirs;
    case RingFault::kBadFrame: {
      char buf[96];
      std::snprintf(buf, sizeof buf, "identifier 0x%llX, length %llu",
                    static_cast<unsigned long long>(f.theirs >> 8),
                    static_cast<unsigned long long>(f.theirs & 0xFF));
      return "frame " + mine + " has " + buf + " (out of range)";
    }
  }
  return "";
}

RingProducer::RingProducer(SharedFrameRing& ring) noexcept
    : ring_(&ring), head_(ring.head.load(std::memory_order_acquire)) {
  (void)check_tail(ring.tail.load(std::memory_order_acquire));
}

bool RingProducer::check_tail(std::uint64_t tail) noexcept {
  if (head_ - tail <= static_cast<std::uint64_t>(kSharedRingFrames)) return true;
  fault_ = {RingFault::kOutOfRange, head_, tail};
  return false;
}

bool RingProducer::push(const CanFrame& f) noexcept {
  if (faulted()) return false;
  const std::uint64_t h = ring_->head.load(std::memory_order_relaxed);
  if (h != head_) {
    fault_ = {RingFault::kOwnIndexChanged, head_, h};
    return false;
  }
  const std::uint64_t t = ring_->tail.load(std::memory_order_acquire);
  if (!check_tail(t)) return false;
  if (head_ - t == static_cast<std::uint64_t>(kSharedRingFrames)) {
    ring_->dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  SharedFrameSlot& s = ring_->slots[head_ & kMask];
  s.frame = f;
  s.seq = head_;
  ++head_;
  ring_->head.store(head_, std::memory_order_release);
  return true;
}

RingConsumer::RingConsumer(SharedFrameRing& ring, bool skip_pending) noexcept
    : ring_(&ring), tail_(ring.tail.load(std::memory_order_acquire)) {
  if (skip_pending) {
    tail_ = ring.head.load(std::memory_order_acquire);
    ring.tail.store(tail_, std::memory_order_release);
  }
}

bool RingConsumer::fail(RingFault what, std::uint64_t theirs) noexcept {
  fault_ = {what, tail_, theirs};
  return false;
}

bool RingConsumer::pop(CanFrame& f) noexcept {
  if (faulted()) return false;
  const std::uint64_t t = ring_->tail.load(std::memory_order_relaxed);
  if (t != tail_) return fail(RingFault::kOwnIndexChanged, t);
  const std::uint64_t h = ring_->head.load(std::memory_order_acquire);
  if (h == tail_) return false;
  if (h - tail_ > static_cast<std::uint64_t>(kSharedRingFrames)) {
    return fail(RingFault::kOutOfRange, h);
  }
  const SharedFrameSlot& s = ring_->slots[tail_ & kMask];  // in bounds whatever the indices
  const CanFrame got = s.frame;
  if (s.seq != tail_) return fail(RingFault::kSequence, s.seq);
  if (got.id > 0x7FF || got.dlc > kMaxDataBytes) {
    return fail(RingFault::kBadFrame, (std::uint64_t{got.id} << 8) | got.dlc);
  }
  f = got;
  ++tail_;
  ring_->tail.store(tail_, std::memory_order_release);
  return true;
}

std::size_t shared_bus_head_offset(int remote, bool to_host) noexcept {
  const std::size_t ring =
      to_host ? offsetof(SharedBusLayout, to_host) : offsetof(SharedBusLayout, to_remote);
  return sizeof(ShmHeader) + ring + static_cast<std::size_t>(remote) * sizeof(SharedFrameRing) +
         offsetof(SharedFrameRing, head);
}

SharedBusHost::SharedBusHost(const std::string& name, const VirtualBusConfig& config,
                             const std::vector<std::string>& remotes)
    : name_(name), bus_(config), remotes_(remotes) {
  if (name.size() < 2 || name[0] != '/' || name.find('/', 1) != std::string::npos) {
    throw std::runtime_error(name +
                             ": a shared bus is named like \"/icub-left_hip\" (one leading slash)");
  }
  if (remotes.empty() || remotes.size() > static_cast<std::size_t>(kSharedBusMaxRemotes)) {
    throw std::runtime_error(name + ": 1 to " + std::to_string(kSharedBusMaxRemotes) +
                             " remote nodes expected");
  }
  for (const std::string& r : remotes) {
    if (r.empty() || r.size() >= kSharedNodeNameBytes) {
      throw std::runtime_error(name + ": remote name '" + r + "' must have 1 to " +
                               std::to_string(kSharedNodeNameBytes - 1) + " characters");
    }
  }
  segment_ = ShmSegment::create(name, sizeof(SharedBusLayout));
  shm_ = new (segment_.data()) SharedBusLayout;
  for (std::size_t i = 0; i < remotes.size(); ++i) {
    std::memcpy(shm_->names[i], remotes[i].c_str(), remotes[i].size() + 1);
    nodes_.push_back(bus_.attach(remotes[i]));
    from_remote_[i] = RingConsumer(shm_->to_host[i]);
    to_remote_[i] = RingProducer(shm_->to_remote[i]);
  }
  shm_->remotes = static_cast<std::uint32_t>(remotes.size());
  segment_.publish(kMagic);  // last: a remote attaching early sees an unpublished segment
}

void SharedBusHost::pump(std::int64_t now_ns) noexcept {
  // What the remotes queued since the last pump is queued now (it contends at this instant).
  bus_.advance_to(now_ns);
  if (corrupt_) return;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    RingConsumer& from = from_remote_[i];
    CanFrame f;
    // Bounded: a head written far ahead by another process is a fault, not a long loop. A full
    // transmit queue counts the frame in the node's tx_dropped.
    for (int k = 0; k < kSharedRingFrames && from.pop(f); ++k) (void)bus_.enqueue(nodes_[i], f);
    corrupt_ = corrupt_ || from.faulted();
  }
  bus_.advance_to(now_ns);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (;;) {
      const int n = bus_.receive(nodes_[i], scratch_);
      // A full ring counts the frame in its dropped (the remote's rx_dropped).
      for (int k = 0; k < n; ++k) {
        (void)to_remote_[i].push(scratch_[static_cast<std::size_t>(k)]);
      }
      if (n < static_cast<int>(scratch_.size())) break;
    }
    corrupt_ = corrupt_ || to_remote_[i].faulted();
  }
}

std::uint64_t SharedBusHost::remote_rx_dropped(int remote) const noexcept {
  return shm_->to_remote[remote].dropped.load(std::memory_order_relaxed);
}

std::string SharedBusHost::corruption() const {
  std::string s;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const auto add = [&](const RingFaultInfo& f, const char* ring) {
      if (f.fault == RingFault::kNone) return;
      s += (s.empty() ? "" : "; ") + name_ + ": the ring " + ring + " remote node '" + remotes_[i] +
           "': " + describe(f);
    };
    add(from_remote_[i].fault(), "from");
    add(to_remote_[i].fault(), "to");
  }
  return s;
}

SharedBusPort::SharedBusPort(const std::string& name, const std::string& node)
    : name_(name), node_(node) {
  std::string detail;
  switch (ShmSegment::attach(name, sizeof(SharedBusLayout), kMagic, segment_, detail)) {
    case ShmAttach::kOk:
      break;
    case ShmAttach::kAbsent:
      throw std::runtime_error(name +
                               ": no such shared bus (start the process that owns it first)");
    case ShmAttach::kOwnerDead:
      throw std::runtime_error(name + ": " + detail + " (start the process that owns it again)");
    case ShmAttach::kWrongSize:
      throw std::runtime_error(name + ": not a shared bus of this build (" + detail + ")");
    case ShmAttach::kNotReady:
      throw std::runtime_error(name + ": not a ready shared bus of this version");
  }
  auto* layout = static_cast<SharedBusLayout*>(segment_.data());
  const std::uint32_t remotes =
      std::min<std::uint32_t>(layout->remotes, static_cast<std::uint32_t>(kSharedBusMaxRemotes));
  std::string offered;
  for (std::uint32_t i = 0; i < remotes; ++i) {
    const std::string n(layout->names[i], ::strnlen(layout->names[i], kSharedNodeNameBytes));
    if (node != n) {
      offered += (offered.empty() ? "" : ", ") + n;
      continue;
    }
    const bool taken_over = segment_.claim_slot(static_cast<int>(i), "remote node '" + node + "'");
    tx_ = RingProducer(layout->to_host[i]);
    rx_ring_ = &layout->to_remote[i];
    rx_ = RingConsumer(layout->to_remote[i], taken_over);
    if (corrupt()) throw std::runtime_error(corruption());
    return;
  }
  throw std::runtime_error(name + ": no remote node '" + node + "' (the bus offers: " + offered +
                           ")");
}

int SharedBusPort::send(std::span<const CanFrame> frames) noexcept {
  int k = 0;
  for (const CanFrame& f : frames) k += tx_.push(f) ? 1 : 0;
  status_.sent += static_cast<std::uint64_t>(k);
  status_.tx_dropped += frames.size() - static_cast<std::size_t>(k);
  return k;
}

int SharedBusPort::receive(std::span<CanFrame> out) noexcept {
  int k = 0;
  while (k < static_cast<int>(out.size()) && rx_.pop(out[static_cast<std::size_t>(k)])) ++k;
  status_.received += static_cast<std::uint64_t>(k);
  return k;
}

TransportStatus SharedBusPort::status() const noexcept {
  TransportStatus s = status_;
  s.rx_dropped = rx_ring_->dropped.load(std::memory_order_relaxed);
  s.bus_off = corrupt();
  return s;
}

std::string SharedBusPort::corruption() const {
  std::string s;
  if (tx_.faulted())
    s = name_ + ": the ring from remote node '" + node_ + "': " + describe(tx_.fault());
  if (rx_.faulted()) {
    s += (s.empty() ? "" : "; ") + name_ + ": the ring to remote node '" + node_ +
         "': " + describe(rx_.fault());
  }
  return s;
}

}  // namespace icub::firmware_if
