// The virtual bus across processes, for paced two-process runs (simulator with its boards in
// one, the controller in the other). One process owns the bus (SharedBusHost: a VirtualBus in
// its memory, wire time and arbitration as in-process); the others attach through a POSIX shared
// memory segment (firmware_if/shm_segment.hpp: the owner and each remote node's slot held by a
// lock the kernel drops when the process dies). Each remote node has two single-producer/
// single-consumer rings there: frames it sends (it produces, the host consumes) and frames it
// receives (the host produces). No locks and no system calls after set-up: the rings use
// acquire/release atomics, so a full ring drops and counts rather than waits.
//
// Another process of the same user can write anything into the segment: each side keeps its own
// index in its own memory and checks what it reads (the other side's index within the ring's
// capacity, its own unchanged, every frame's sequence number and fields), so garbage is reported
// (the ring faulted, the bus declared corrupt), never followed; a read moves at most the ring's
// capacity.
//
//   host:   SharedBusHost bus("/icub-left_hip", config, {"controller"});  // creates the segment
//           each period: bus.pump(now_ns)   // remote sends -> bus -> remote receives
//           outside the tick: bus.corrupt(), bus.corruption()
//   remote: SharedBusPort port("/icub-left_hip", "controller");            // attaches
//           port.send(...), port.receive(...)  (CanTransport; a corrupt bus reports bus_off)
//
// The host's own nodes (boards living in the host process) are ordinary VirtualBusPorts on
// bus.bus(). Set-up allocates and throws std::runtime_error naming the segment: a live owner's
// segment or a remote node a live process holds are refused; a dead one's are reclaimed.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware_if/shm_segment.hpp"
#include "firmware_if/transport.hpp"
#include "firmware_if/virtual_bus.hpp"

namespace icub::firmware_if {

inline constexpr int kSharedBusMaxRemotes = kShmMaxSlots;
inline constexpr int kSharedRingFrames = 1024;  // per direction and remote node (power of two)
static_assert((kSharedRingFrames & (kSharedRingFrames - 1)) == 0);

// Frame k of a ring, in slot k % kSharedRingFrames, carries seq = k.
struct SharedFrameSlot {
  std::uint64_t seq = 0;
  CanFrame frame;
};

// A single-producer/single-consumer ring of frames in shared memory (trivially copyable layout).
struct SharedFrameRing {
  alignas(64) std::atomic<std::uint64_t> head{0};     // next write (the producer's)
  alignas(64) std::atomic<std::uint64_t> tail{0};     // next read (the consumer's)
  alignas(64) std::atomic<std::uint64_t> dropped{0};  // pushes refused because full
  SharedFrameSlot slots[kSharedRingFrames];
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "shared rings need lock-free atomics");

// What a ring's user found that no producer or consumer of this protocol writes.
enum class RingFault : std::uint8_t {
  kNone,
  kOwnIndexChanged,  // its own index (head for the producer, tail for the consumer) overwritten
  kOutOfRange,       // the other side's index more than the capacity away, or behind its own
  kSequence,         // a frame's sequence number is not its position
  kBadFrame,         // a frame's identifier or length out of range
};
struct RingFaultInfo {
  RingFault fault = RingFault::kNone;
  std::uint64_t mine = 0;    // this side's index
  std::uint64_t theirs = 0;  // what was read instead (an index, a sequence, an id << 8 | dlc)
};
// "head 5 of the ring moved to 9 by another writer" and the like (allocates).
std::string describe(const RingFaultInfo& f);

// One side of a ring, its index kept in its own memory. Once faulted it moves nothing (push and
// pop return false) and fault() says what it found. noexcept, no heap.
class RingProducer {
 public:
  RingProducer() = default;
  explicit RingProducer(SharedFrameRing& ring) noexcept;  // continues at the ring's head
  // False: full (counted in the ring's dropped) or faulted.
  [[nodiscard]] bool push(const CanFrame& f) noexcept;
  const RingFaultInfo& fault() const noexcept { return fault_; }
  bool faulted() const noexcept { return fault_.fault != RingFault::kNone; }

 private:
  bool check_tail(std::uint64_t tail) noexcept;
  SharedFrameRing* ring_ = nullptr;
  std::uint64_t head_ = 0;
  RingFaultInfo fault_{};
};
class RingConsumer {
 public:
  RingConsumer() = default;
  // skip_pending: starts at the ring's head, dropping what was queued for an earlier consumer.
  explicit RingConsumer(SharedFrameRing& ring, bool skip_pending = false) noexcept;
  // False: empty or faulted.
  [[nodiscard]] bool pop(CanFrame& f) noexcept;
  const RingFaultInfo& fault() const noexcept { return fault_; }
  bool faulted() const noexcept { return fault_.fault != RingFault::kNone; }

 private:
  bool fail(RingFault what, std::uint64_t theirs) noexcept;
  SharedFrameRing* ring_ = nullptr;
  std::uint64_t tail_ = 0;
  RingFaultInfo fault_{};
};

inline constexpr std::size_t kSharedNodeNameBytes = 32;

// The segment's data (after its ShmHeader).
struct SharedBusLayout {
  std::uint32_t remotes = 0;
  char names[kSharedBusMaxRemotes][kSharedNodeNameBytes] = {};
  SharedFrameRing to_host[kSharedBusMaxRemotes];    // a remote's sends
  SharedFrameRing to_remote[kSharedBusMaxRemotes];  // what reaches a remote
};
// Where a ring's head lies in the segment's file (a test that corrupts it from outside).
std::size_t shared_bus_head_offset(int remote, bool to_host) noexcept;

class SharedBusHost {
 public:
  // Creates the segment `name` ("/icub-..."), with one remote slot per name in `remotes`; they
  // attach by those names. A segment of that name whose owner has died is replaced
  // (reclaimed_from() its pid); a live owner's is refused.
  SharedBusHost(const std::string& name, const VirtualBusConfig& config,
                const std::vector<std::string>& remotes);
  SharedBusHost(const SharedBusHost&) = delete;
  SharedBusHost& operator=(const SharedBusHost&) = delete;

  // Moves what the remotes sent onto the bus (queued now; at most a ring's capacity per remote),
  // runs the bus to now_ns, and hands each remote what reached it. noexcept, no heap. A corrupt
  // ring declares the bus corrupt: from then on no frame crosses the segment.
  void pump(std::int64_t now_ns) noexcept;

  VirtualBus& bus() noexcept { return bus_; }
  const std::string& name() const noexcept { return name_; }
  // Frames a remote's full receive ring could not take.
  std::uint64_t remote_rx_dropped(int remote) const noexcept;
  bool corrupt() const noexcept { return corrupt_; }
  // Which ring and what was found (allocates: outside the tick); "" while not corrupt.
  std::string corruption() const;
  int reclaimed_from() const noexcept { return segment_.reclaimed_from(); }

 private:
  std::string name_;
  VirtualBus bus_;
  std::vector<int> nodes_;  // the bus node of each remote
  std::vector<std::string> remotes_;
  ShmSegment segment_;
  SharedBusLayout* shm_ = nullptr;
  std::array<RingConsumer, kSharedBusMaxRemotes> from_remote_{};
  std::array<RingProducer, kSharedBusMaxRemotes> to_remote_{};
  bool corrupt_ = false;
  std::array<CanFrame, 64> scratch_{};
};

class SharedBusPort final : public CanTransport {
 public:
  // Attaches to the segment `name` as the remote `node` (one of the host's remote names). A node
  // another live process holds is refused (naming its pid); one whose holder died is taken over,
  // the frames queued for that holder dropped.
  SharedBusPort(const std::string& name, const std::string& node);
  SharedBusPort(const SharedBusPort&) = delete;
  SharedBusPort& operator=(const SharedBusPort&) = delete;

  [[nodiscard]] int send(std::span<const CanFrame> frames) noexcept override;
  int receive(std::span<CanFrame> out) noexcept override;
  // bus_off once a ring is corrupt.
  TransportStatus status() const noexcept override;

  bool corrupt() const noexcept { return tx_.faulted() || rx_.faulted(); }
  // Which ring and what was found (allocates: outside the tick); "" while not corrupt.
  std::string corruption() const;

 private:
  std::string name_, node_;
  ShmSegment segment_;
  SharedFrameRing* rx_ring_ = nullptr;
  RingProducer tx_;
  RingConsumer rx_;
  TransportStatus status_;
};

}  // namespace icub::firmware_if
