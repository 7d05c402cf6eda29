#pragma once
// Single-producer single-consumer "latest value" triple buffer. The producer (a DDS listener
// thread) fills back(), then publish(); the consumer (e.g. the client's 1 kHz servo thread) calls
// read() and gets the newest published value. Neither side blocks, locks or allocates in here:
// ownership of the three buffers moves by one atomic exchange.

#include <array>
#include <atomic>
#include <cstdint>

namespace hvss::transport {

template <class T>
class LatestSlot {
 public:
  // Producer side.
  T& back() { return buf_[back_]; }
  void publish() {
    const uint8_t prev =
        middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }

  // Consumer side: the newest published value (nullptr before the first publish). The reference
  // stays valid and unchanged until the consumer's next read().
  const T* read() {
    if (middle_.load(std::memory_order_relaxed) & kFresh) {
      const uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = prev & kIndex;
      has_value_ = true;
    }
    return has_value_ ? &buf_[front_] : nullptr;
  }

 private:
  static constexpr uint8_t kIndex = 0x3;
  static constexpr uint8_t kFresh = 0x4;
  std::array<T, 3> buf_{};
  uint8_t back_ = 0;                // producer's
  std::atomic<uint8_t> middle_{1};  // shared; kFresh set = not yet seen by the consumer
  uint8_t front_ = 2;               // consumer's
  bool has_value_ = false;          // consumer's
};

}  // namespace hvss::transport
