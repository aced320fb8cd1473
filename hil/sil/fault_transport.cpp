#include "hil/sil/fault_transport.hpp"

namespace icub::hil {

FaultInjectingTransport::FaultInjectingTransport(firmware_if::CanTransport& inner,
                                                 std::uint64_t seed, int delay_capacity)
    : inner_(&inner),
      rng_(seed),
      held_(static_cast<std::size_t>(delay_capacity < 1 ? 1 : delay_capacity)) {}

int FaultSets::delay_cycles(const firmware_if::CanFrame& f) const noexcept {
  int d = 0;
  for (int k = 0; k < kMax; ++k) {
    const FrameFaults& s = sets[static_cast<std::size_t>(k)];
    if (used[static_cast<std::size_t>(k)] && s.delay_cycles > d && s.selects(f)) {
      d = s.delay_cycles;
    }
  }
  return d;
}

int FaultInjectingTransport::add(FaultSets& s, const FrameFaults& f) noexcept {
  for (int k = 0; k < FaultSets::kMax; ++k) {
    if (!s.used[static_cast<std::size_t>(k)]) {
      s.sets[static_cast<std::size_t>(k)] = f;
      s.used[static_cast<std::size_t>(k)] = true;
      return k;
    }
  }
  return -1;
}

void FaultInjectingTransport::remove(FaultSets& s, int handle) noexcept {
  if (handle < 0 || handle >= FaultSets::kMax) return;
  s.used[static_cast<std::size_t>(handle)] = false;
  s.sets[static_cast<std::size_t>(handle)] = {};
}

void FaultInjectingTransport::set(FaultSets& s, const FrameFaults& f) noexcept {
  s = {};
  s.sets[0] = f;
  s.used[0] = true;
}

bool FaultInjectingTransport::chance(double p) noexcept {
  if (p <= 0.0) return false;
  return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p;
}

bool FaultInjectingTransport::apply(const FrameFaults& f, FaultCounters& c,
                                    firmware_if::CanFrame& frame, bool& duplicate) noexcept {
  duplicate = false;
  if (!f.selects(frame)) return true;
  // Cycle c of every period: c = the number of receive() calls before this one.
  const bool in_burst =
      f.burst_period_cycles > 0 &&
      static_cast<int>(cycle_ % static_cast<std::uint64_t>(f.burst_period_cycles)) <
          f.burst_length_cycles;
  if (f.silent || in_burst || chance(f.drop_probability)) {
    ++c.dropped;
    return false;
  }
  if (frame.dlc > 0 && chance(f.corrupt_probability)) {
    const auto bit = std::uniform_int_distribution<int>(0, 8 * frame.dlc - 1)(rng_);
    frame.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    ++c.corrupted;
  }
  if (chance(f.wrong_dlc_probability)) {
    const int other = std::uniform_int_distribution<int>(0, 7)(rng_);
    frame.dlc = static_cast<std::uint8_t>(other >= frame.dlc ? other + 1 : other);
    ++c.wrong_dlc;
  }
  if (chance(f.duplicate_probability)) {
    duplicate = true;
    ++c.duplicated;
  }
  return true;
}

bool FaultInjectingTransport::apply(const FaultSets& s, FaultCounters& c,
                                    firmware_if::CanFrame& frame, bool& duplicate) noexcept {
  duplicate = false;
  for (int k = 0; k < FaultSets::kMax; ++k) {
    if (!s.used[static_cast<std::size_t>(k)]) continue;
    bool dup = false;
    if (!apply(s.sets[static_cast<std::size_t>(k)], c, frame, dup)) return false;
    duplicate = duplicate || dup;
  }
  return true;
}

int FaultInjectingTransport::send(std::span<const firmware_if::CanFrame> frames) noexcept {
  if (!tx_.any()) return inner_->send(frames);
  int accepted = 0;
  for (const firmware_if::CanFrame& original : frames) {
    firmware_if::CanFrame f = original;
    bool dup = false;
    if (!apply(tx_, tx_count_, f, dup)) {
      ++accepted;  // the sender believes it went out
      continue;
    }
    accepted += inner_->send({&f, 1});
    if (dup) (void)inner_->send({&f, 1});  // the sender counts the original only
  }
  return accepted;
}

int FaultInjectingTransport::receive(std::span<firmware_if::CanFrame> out) noexcept {
  const auto room = static_cast<int>(out.size());
  const std::int64_t clock_ns = inner_->receive_clock_ns();
  int k = 0;
  // Delayed frames that are due, oldest first (they arrived before this cycle's); a late one
  // received now.
  while (k < room && held_size_ > 0 && held_[held_head_].due_cycle <= cycle_) {
    const Held& h = held_[held_head_];
    firmware_if::CanFrame& f = out[static_cast<std::size_t>(k++)];
    f = h.frame;
    if (h.held_clock_ns != firmware_if::kNoReceiveClock &&
        clock_ns != firmware_if::kNoReceiveClock && f.timestamp_ns != 0) {
      f.timestamp_ns += clock_ns - h.held_clock_ns;
    }
    held_head_ = (held_head_ + 1) % held_.size();
    --held_size_;
  }
  auto hold = [&](const firmware_if::CanFrame& f, std::uint64_t due, std::int64_t held_clock) {
    if (held_size_ == held_.size()) {
      ++rx_count_.dropped;
      return;
    }
    held_[(held_head_ + held_size_) % held_.size()] = {f, due, held_clock};
    ++held_size_;
  };
  // This cycle's frames through the faults: out now, or held delay_cycles (or, when out is
  // full, until the next call).
  for (;;) {
    const int n = inner_->receive(scratch_);
    for (int i = 0; i < n; ++i) {
      firmware_if::CanFrame f = scratch_[static_cast<std::size_t>(i)];
      bool dup = false;
      if (!apply(rx_, rx_count_, f, dup)) continue;
      const int delay = rx_.delay_cycles(f);
      for (int copy = 0; copy < (dup ? 2 : 1); ++copy) {
        if (delay > 0) {
          ++rx_count_.delayed;
          hold(f, cycle_ + static_cast<std::uint64_t>(delay), clock_ns);
        } else if (k < room) {
          out[static_cast<std::size_t>(k++)] = f;
        } else {
          hold(f, cycle_ + 1, firmware_if::kNoReceiveClock);  // out is full: the next call
        }
      }
    }
    if (n < static_cast<int>(scratch_.size())) break;
  }
  ++cycle_;
  return k;
}

}  // namespace icub::hil
