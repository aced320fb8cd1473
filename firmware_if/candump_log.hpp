// Bus logs in the can-utils `candump -l` format, one frame per line:
//   (1700000000.000135) can3 10F#666C9A9344480000
// so that `log2asc`, `canplayer` and `cansniffer`-minded users read them with their own tools.
// format_candump_line is heap-free; CandumpRecorder stores records in preallocated memory while
// the bus runs and writes them out when its owner says (off the tick).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "firmware_if/can_frame.hpp"
#include "firmware_if/virtual_bus.hpp"

namespace icub::firmware_if {

// Lockstep logs start at this fixed epoch, so that the same run gives the same bytes (log2asc
// needs a non-zero epoch for its relative times).
inline constexpr std::int64_t kSilLogEpoch_s = 1700000000;

// Writes "(<s>.<us>) <interface> <ID>#<DATA>\n" into out; returns the length, or 0 when out is too
// small (64 bytes always suffice for interface names up to 16 characters).
int format_candump_line(const CanFrame& frame, const char* interface, std::int64_t time_ns,
                        std::span<char> out) noexcept;

// Records the frames of one or more buses (each observed under an interface name).
class CandumpRecorder {
 public:
  // capacity: records kept before the oldest are overwritten (counted in overwritten()).
  explicit CandumpRecorder(std::size_t capacity, std::int64_t epoch_s = kSilLogEpoch_s);

  // An observer that records a bus's frames as `interface`; attach it with
  // VirtualBus::set_observer. The recorder must outlive the bus's use of it.
  BusObserver& observer(const std::string& interface);

  void record(const CanFrame& frame, int interface_index, std::int64_t time_ns) noexcept;
  // Writes every record held, oldest first, and forgets them.
  void write(std::ostream& out);
  std::uint64_t overwritten() const noexcept { return overwritten_; }
  std::size_t size() const noexcept { return size_; }

 private:
  struct Record {
    CanFrame frame;
    int interface = 0;
    std::int64_t time_ns = 0;
  };
  class Tap final : public BusObserver {
   public:
    Tap(CandumpRecorder* owner, int index) : owner_(owner), index_(index) {}
    void on_frame(const CanFrame& frame, int, std::int64_t, std::int64_t end_ns) noexcept override {
      owner_->record(frame, index_, end_ns);
    }

   private:
    CandumpRecorder* owner_;
    int index_;
  };

  std::vector<Record> records_;
  std::size_t head_ = 0, size_ = 0;
  std::uint64_t overwritten_ = 0;
  std::int64_t epoch_s_;
  std::vector<std::string> interfaces_;
  std::vector<std::unique_ptr<Tap>> taps_;
};

}  // namespace icub::firmware_if
