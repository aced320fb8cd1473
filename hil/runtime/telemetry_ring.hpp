// How telemetry leaves the control loop (docs/design.md, real-time rules): a lock-free ring with
// one producer (the loop) and one consumer (the logger thread). Storage is allocated at
// construction; try_push and try_pop are noexcept, heap-free and never wait: a full ring refuses
// the record and counts it as dropped, so a slow logger costs records, never a deadline.
//
// Indices grow without wrapping (64 bits) and are published with release stores and read with
// acquire loads; each side keeps its own index, its cached copy of the other's and its counter
// on its own cache line, so that the two threads do not share lines they write.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace icub::hil {

inline constexpr std::size_t kCacheLine_bytes = 64;

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing copies records as plain bytes");
  static_assert(std::is_default_constructible_v<T>, "SpscRing preallocates its slots");
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
                "SpscRing needs lock-free atomics");

 public:
  // capacity: a power of two >= 2, else std::invalid_argument.
  explicit SpscRing(std::size_t capacity)
      : slots_(checked(capacity) ? new T[capacity]() : nullptr), mask_(capacity - 1) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side. False (and counted in dropped()) when full.
  [[nodiscard]] bool try_push(const T& record) noexcept {
    const std::uint64_t head = producer_.head.load(std::memory_order_relaxed);
    if (head - producer_.cached_tail > mask_) {
      producer_.cached_tail = consumer_.tail.load(std::memory_order_acquire);
      if (head - producer_.cached_tail > mask_) {
        producer_.dropped.store(producer_.dropped.load(std::memory_order_relaxed) + 1,
                                std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & mask_] = record;
    producer_.head.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. False when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::uint64_t tail = consumer_.tail.load(std::memory_order_relaxed);
    if (tail == consumer_.cached_head) {
      consumer_.cached_head = producer_.head.load(std::memory_order_acquire);
      if (tail == consumer_.cached_head) return false;
    }
    out = slots_[tail & mask_];
    consumer_.tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const noexcept { return mask_ + 1; }
  // Records waiting; exact only when neither side is running.
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(producer_.head.load(std::memory_order_acquire) -
                                    consumer_.tail.load(std::memory_order_acquire));
  }
  std::uint64_t pushed() const noexcept { return producer_.head.load(std::memory_order_acquire); }
  std::uint64_t dropped() const noexcept {
    return producer_.dropped.load(std::memory_order_relaxed);
  }

 private:
  static bool checked(std::size_t capacity) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing: capacity " + std::to_string(capacity) +
                                  " must be a power of two >= 2 (e.g. 4096)");
    }
    return true;
  }

  struct alignas(kCacheLine_bytes) Producer {
    std::atomic<std::uint64_t> head{0};     // next slot to write
    std::uint64_t cached_tail = 0;          // the consumer's tail, as last seen
    std::atomic<std::uint64_t> dropped{0};  // written by the producer only
  };
  struct alignas(kCacheLine_bytes) Consumer {
    std::atomic<std::uint64_t> tail{0};  // next slot to read
    std::uint64_t cached_head = 0;       // the producer's head, as last seen
  };

  std::unique_ptr<T[]> slots_;
  std::size_t mask_;
  Producer producer_;
  Consumer consumer_;
};

}  // namespace icub::hil
