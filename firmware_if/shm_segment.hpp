// A POSIX shared memory segment with one owner (the process that creates it) and numbered slots
// (the processes that attach to it), each known while it lives: what the cross-process virtual
// bus (firmware_if/shared_bus.hpp) and the supervisor link (hil/runtime/supervisor_link.hpp)
// are made of.
//
// Who is alive: open file description locks (fcntl F_OFD_SETLK). The owner holds a write lock on
// byte 0 of the segment's file, an attacher one on byte 1 + its slot, for as long as it has the
// segment open. The kernel drops a process's locks when it dies, however it dies (SIGKILL too),
// so a lock that can be taken marks a dead holder: no pid that could be reused, no start time to
// compare. The pids in the header only name the holders in messages.
//
//   owner:    ShmSegment seg = ShmSegment::create("/icub-x", bytes);  // a dead owner's: reclaimed
//             new (seg.data()) Layout; ... seg.publish(kMagic);       // attachers may use it now
//   attacher: ShmSegment seg; std::string why;
//             if (ShmSegment::attach("/icub-x", bytes, kMagic, seg, why) != ShmAttach::kOk) ...
//             seg.claim_slot(0, "the controller");                    // a live holder: refused
//
// The owner removes the name when it closes the segment; remove_if_dead() removes one whose owner
// has died. Set-up only (allocates, throws std::runtime_error naming the segment).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

namespace icub::firmware_if {

inline constexpr int kShmMaxSlots = 8;

// The segment's first bytes; the user's data follows (data()).
struct alignas(64) ShmHeader {
  std::atomic<std::uint64_t> magic{0};  // the user's, stored by publish() (0: not ready, reclaimed)
  std::atomic<std::int32_t> owner_pid{0};
  std::atomic<std::int32_t> slot_pid[kShmMaxSlots]{};  // the last holder of each slot (0: none)
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free &&
                  std::atomic<std::int32_t>::is_always_lock_free,
              "a shared header needs lock-free atomics");

enum class ShmAttach {
  kOk,
  kAbsent,     // no segment of that name
  kOwnerDead,  // its owner has died: a segment left by an ended run
  kNotReady,   // the owner has not published it (yet), or it is another kind of segment
  kWrongSize,  // not the size this build expects
};

class ShmSegment {
 public:
  ShmSegment() = default;
  ~ShmSegment();
  ShmSegment(ShmSegment&& other) noexcept;
  ShmSegment& operator=(ShmSegment&& other) noexcept;
  ShmSegment(const ShmSegment&) = delete;
  ShmSegment& operator=(const ShmSegment&) = delete;

  // Creates `name` ("/word") with `bytes` of zeroed data after the header, owned by this process.
  // A segment of that name whose owner has died is reclaimed (removed and created anew,
  // reclaimed_from() its owner's pid); one whose owner lives is refused, naming its pid.
  static ShmSegment create(const std::string& name, std::size_t bytes);
  // Opens `name` (`bytes` of data) once its owner lives and has published `magic`; anything else
  // is returned, with `detail` saying it (the waiting callers retry).
  static ShmAttach attach(const std::string& name, std::size_t bytes, std::uint64_t magic,
                          ShmSegment& out, std::string& detail);

  // The owner: the data is ready (the attachers check the magic).
  void publish(std::uint64_t magic) noexcept;
  // Takes slot `slot` for this process (what: its name in the message). A slot a live process
  // holds is refused (std::runtime_error naming the segment, the slot and the holder's pid).
  // Returns whether an earlier holder, now gone, had it.
  bool claim_slot(int slot, const std::string& what);
  // Whether the owner is alive (for an attacher: the segment is still in use).
  bool owner_alive() const noexcept;

  void* data() const noexcept { return data_; }
  ShmHeader* header() const noexcept { return header_; }
  const std::string& name() const noexcept { return name_; }
  int reclaimed_from() const noexcept { return reclaimed_from_; }
  bool valid() const noexcept { return header_ != nullptr; }

 private:
  void close() noexcept;
  std::string name_;
  int fd_ = -1;
  ShmHeader* header_ = nullptr;
  void* data_ = nullptr;
  std::size_t map_bytes_ = 0;
  bool owner_ = false;
  int reclaimed_from_ = 0;
};

// What remove_if_dead found.
enum class ShmRemoval { kAbsent, kRemoved, kInUse };
// Removes `name` unless a live owner holds it (then its pid in *owner_pid); after a run whose
// processes were killed. Never throws.
ShmRemoval remove_if_dead(const std::string& name, int* owner_pid = nullptr) noexcept;

}  // namespace icub::firmware_if
