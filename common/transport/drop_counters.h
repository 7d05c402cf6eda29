#pragma once
// Why a received sample was not delivered, and how often. Readers count every drop by reason;
// nothing that fails a check is ever handed to user code.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace hvss::transport {

enum class DropReason : uint8_t {
  kMalformed = 0,  // protobuf parse failure
  kOversized,      // payload larger than the kind's cap (not even parsed)
  kWrongVersion,   // message version != kWireVersion
  kWrongKind,      // envelope kind does not match the topic's kind
  kNonFinite,      // NaN or Inf in any double/float field, at any depth
  kInvalid,        // structurally wrong: key/seat mismatch, bad array sizes, bad scale, ...
};
inline constexpr std::size_t kDropReasonCount = 6;

const char* to_string(DropReason reason);

// Plain snapshot of DropCounters.
struct DropCounts {
  std::array<uint64_t, kDropReasonCount> by_reason{};
  uint64_t operator[](DropReason r) const { return by_reason[static_cast<std::size_t>(r)]; }
  uint64_t total() const {
    uint64_t t = 0;
    for (auto v : by_reason) t += v;
    return t;
  }
};

// Incremented by the DDS listener thread, read from anywhere: relaxed atomics, because a counter
// is a statistic, not a synchronisation point.
class DropCounters {
 public:
  void count(DropReason r) {
    c_[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
  }
  DropCounts snapshot() const {
    DropCounts out;
    for (std::size_t i = 0; i < kDropReasonCount; ++i) {
      out.by_reason[i] = c_[i].load(std::memory_order_relaxed);
    }
    return out;
  }

 private:
  std::array<std::atomic<uint64_t>, kDropReasonCount> c_{};
};

}  // namespace hvss::transport
