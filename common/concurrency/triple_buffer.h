#pragma once
// Latest-value handover between exactly one writer thread and one reader thread, wait-free on
// both sides (each operation is one atomic exchange, plus a copy of T for publish(value); no
// loop, no lock, no allocation). The one latest-value slot of hvss, used where the reader wants
// the NEWEST value and may skip intermediate ones: a DDS listener hands each decoded sample to
// its consumer (common/transport/reader.h), the server's listener each seat's newest command to
// the simulation thread (server/network/seat_inbox.h), the client's network thread Feedback to
// the 1 kHz servo loop (docs/ARCHITECTURE.md, Data flow).
//
// Three slots: the writer owns one ("back"), the reader owns one ("front"), the third ("middle")
// holds the latest published value. publish() fills back and swaps it with middle, marking middle
// fresh; the reader's take() swaps front with middle only when middle is fresh. The slots are
// never shared: whoever holds an index is the only thread touching that slot, so a value can never
// be torn, whatever T's size. The swap is acq_rel: the writer's stores to the slot happen-before
// the reader's loads of it.
//
// Why not a seqlock: a seqlock reader retries while the writer writes (not wait-free, and the
// copy it makes may be torn until checked), and copying a torn T is only defined for atomics.
// A triple buffer costs 3 * sizeof(T) and never retries.
//
// Two ways to write: publish(value) copies a trivially copyable T (plain data: std::array, no
// Eigen, no std::string), so the copy cannot allocate or throw; back() + publish() fills the
// writer's slot in place and suits any default-constructible T (a decoded protobuf message keeps
// its buffers from one use of the slot to the next). The slot back() returns holds an older
// value: the writer overwrites all of it before publish().

#include <array>
#include <atomic>
#include <cstdint>
#include <new>
#include <type_traits>

namespace hvss::concurrency {

template <typename T>
class TripleBuffer {
  static_assert(std::is_default_constructible_v<T>);

 public:
  TripleBuffer() = default;
  // Starts holding `initial` (latest() before any take(); read() is never null).
  explicit TripleBuffer(const T& initial) noexcept : has_value_(true) {
    slots_.fill(Slot{initial});
  }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // Writer thread only. Wait-free.
  void publish(const T& value) noexcept {
    static_assert(
        std::is_trivially_copyable_v<T>,
        "publish(value) copies: it needs a trivially copyable T (use back() + publish())");
    slots_[back_].value = value;
    publish();
  }

  // Writer thread only: the slot to fill in place, then publish() it.
  T& back() noexcept { return slots_[back_].value; }
  void publish() noexcept {
    const auto old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndexMask;
  }

  // Reader thread only. Wait-free. If a value newer than the last take() was published, moves it
  // to the reader's slot and returns true; otherwise returns false and latest() is unchanged.
  bool take() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const auto old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndexMask;
    has_value_ = true;
    return true;
  }

  // Reader thread only: the value of the last successful take() (the initial value before that).
  const T& latest() const noexcept { return slots_[front_].value; }

  // Reader thread only: take() then latest(), for callers that do not care whether it is new.
  const T& take_latest() noexcept {
    take();
    return latest();
  }

  // Reader thread only: take(), then the newest value, or nullptr while nothing was published
  // (and there was no initial value). The pointee stays unchanged until the next take().
  const T* read() noexcept {
    take();
    return has_value_ ? &latest() : nullptr;
  }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  // One slot per cache line so the writer filling "back" does not invalidate the reader's "front".
  struct alignas(64) Slot {
    T value{};
  };

  std::array<Slot, 3> slots_{};
  // Index of the middle slot, plus kFresh when it holds a value the reader has not taken.
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(64) std::uint8_t back_ = 0;   // writer's private index
  alignas(64) std::uint8_t front_ = 2;  // reader's private index
  bool has_value_ = false;              // reader's: front_ holds a published or initial value
};

}  // namespace hvss::concurrency
