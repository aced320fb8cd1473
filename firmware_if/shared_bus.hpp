// The virtual bus across processes, for paced two-process runs (simulator with its boards in
// one, the controller in the other). One process owns the bus (SharedBusHost: a VirtualBus in
// its memory, wire time and arbitration as in-process); the others attach through a POSIX shared
// memory segment. Each remote node has two single-producer/single-consumer rings there: frames
// it sends (it produces, the host consumes) and frames it receives (the host produces). No locks
// and no system calls after set-up: the rings use acquire/release atomics, so a full ring drops
// and counts rather than waits.
//
//   host:   SharedBusHost bus("/icub-left_hip", config, {"controller"});  // creates the segment
//           each period: bus.pump(now_ns)   // remote sends -> bus -> remote receives
//   remote: SharedBusPort port("/icub-left_hip", "controller");            // attaches
//           port.send(...), port.receive(...)  (CanTransport)
//
// The host's own nodes (boards living in the host process) are ordinary VirtualBusPorts on
// bus.bus(). Set-up allocates and throws std::runtime_error naming the segment.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware_if/transport.hpp"
#include "firmware_if/virtual_bus.hpp"

namespace icub::firmware_if {

inline constexpr int kSharedBusMaxRemotes = 8;
inline constexpr int kSharedRingFrames = 1024;  // per direction and remote node (power of two)

// A single-producer/single-consumer ring of frames in shared memory (trivially copyable layout).
struct SharedFrameRing {
  alignas(64) std::atomic<std::uint64_t> head{0};     // next write (producer)
  alignas(64) std::atomic<std::uint64_t> tail{0};     // next read (consumer)
  alignas(64) std::atomic<std::uint64_t> dropped{0};  // pushes refused because full
  CanFrame frames[kSharedRingFrames];

  [[nodiscard]] bool push(const CanFrame& f) noexcept;
  [[nodiscard]] bool pop(CanFrame& f) noexcept;
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "shared rings need lock-free atomics");

struct SharedBusLayout;  // the segment (firmware_if/shared_bus.cpp)

class SharedBusHost {
 public:
  // Creates (or replaces) the segment `name` ("/icub-..."), with one remote slot per name in
  // `remotes`; they attach by those names.
  SharedBusHost(const std::string& name, const VirtualBusConfig& config,
                const std::vector<std::string>& remotes);
  ~SharedBusHost();
  SharedBusHost(const SharedBusHost&) = delete;
  SharedBusHost& operator=(const SharedBusHost&) = delete;

  // Moves what the remotes sent onto the bus (queued now), runs the bus to now_ns, and hands
  // each remote what reached it. noexcept, no heap.
  void pump(std::int64_t now_ns) noexcept;

  VirtualBus& bus() noexcept { return bus_; }
  const std::string& name() const noexcept { return name_; }
  // Frames a remote's full receive ring could not take.
  std::uint64_t remote_rx_dropped(int remote) const noexcept;

 private:
  std::string name_;
  VirtualBus bus_;
  std::vector<int> nodes_;  // the bus node of each remote
  SharedBusLayout* shm_ = nullptr;
  std::size_t bytes_ = 0;
  std::array<CanFrame, 64> scratch_{};
};

class SharedBusPort final : public CanTransport {
 public:
  // Attaches to the segment `name` as the remote `node` (one of the host's remote names).
  SharedBusPort(const std::string& name, const std::string& node);
  ~SharedBusPort() override;
  SharedBusPort(const SharedBusPort&) = delete;
  SharedBusPort& operator=(const SharedBusPort&) = delete;

  [[nodiscard]] int send(std::span<const CanFrame> frames) noexcept override;
  int receive(std::span<CanFrame> out) noexcept override;
  TransportStatus status() const noexcept override;

 private:
  void* map_ = nullptr;
  std::size_t bytes_ = 0;
  SharedFrameRing* tx_ = nullptr;
  SharedFrameRing* rx_ = nullptr;
  TransportStatus status_;
};

}  // namespace icub::firmware_if
