#pragma once
// Bounded single-producer single-consumer FIFO with storage allocated once at construction. The
// servo loop pushes one trace row per tick and a writer thread drains them to a file (the servo
// loop never allocates, locks or logs synchronously: docs/ARCHITECTURE.md). try_push() and
// try_pop() are wait-free (two atomic loads, one store); when the ring is full try_push() returns
// false and the caller counts the drop instead of waiting for the consumer.
//
// Head and tail are free-running 64-bit counters (no wrap-around ambiguity, full vs empty is
// head - tail == capacity); each side caches the other's counter to avoid cache-line ping-pong.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace hvss::concurrency {

template <typename T>
class SpscRing {
  static_assert(std::is_nothrow_copy_assignable_v<T>,
                "SpscRing<T>: push/pop copy T in the servo loop and must not throw");

 public:
  // Throws std::invalid_argument for capacity 0 (setup time).
  explicit SpscRing(std::size_t capacity) : slots_(capacity) {
    if (capacity == 0) throw std::invalid_argument("SpscRing: capacity must be > 0");
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const noexcept { return slots_.size(); }

  // Producer only.
  bool try_push(const T& value) noexcept {
    const auto head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= slots_.size()) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= slots_.size()) return false;
    }
    slots_[head % slots_.size()] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer only.
  bool try_pop(T& out) noexcept {
    const auto tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) return false;
    }
    out = slots_[tail % slots_.size()];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Either side; a snapshot that may be stale by the time it is used.
  std::size_t size_approx() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }

 private:
  std::vector<T> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t cached_tail_ = 0;                   // producer's copy of tail_
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  std::uint64_t cached_head_ = 0;                   // consumer's copy of head_
};

}  // namespace hvss::concurrency
