#pragma once
// Typed reader of one wire message kind. Receives through a Cyclone listener (the fastest path on
// these machines, docs/ARCHITECTURE.md), decodes and checks every sample (codec.h) and hands valid
// ones over
//  - to an optional callback, run on the listener thread, and
//  - to a latest-value slot the owner polls with latest() from one consumer thread.
// Invalid samples are dropped and counted by reason (drops()), never delivered.
//
// The callback must return quickly and must NOT write to DDS: reliable writes issued from inside a
// listener callback intermittently time out on Cyclone 0.10 (docs/ARCHITECTURE.md). Hand data to
// another thread instead (latest(), a queue), and write from there.
//
// Not movable: the listener refers to this object. Destruction stops the listener first and waits
// for a callback in progress.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>

#include "common/concurrency/triple_buffer.h"
#include "common/transport/codec.h"
#include "common/transport/drop_counters.h"
#include "common/transport/envelope.h"
#include "common/transport/raw_endpoint.h"

namespace hvss::transport {

template <WireMessage Msg>
class Reader {
 public:
  static constexpr Kind kKind = MessageKind<Msg>::value;
  using Callback = std::function<void(const Sample<Msg>&)>;

  struct Options {
    // Deliver only this instance key (e.g. a client takes only its own seat's Feedback). Samples
    // of other keys are ignored, not counted as drops.
    std::optional<uint32_t> seat;
    Callback on_sample;
  };

  explicit Reader(const Participant& participant, Options options = {})
      : options_(std::move(options)),
        raw_(participant, kKind,
             [this](const EnvelopeHeader& h, int64_t recv_ns, std::span<const std::byte> p) {
               on_envelope(h, recv_ns, p);
             }) {}
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Newest valid sample so far, or nullptr. One consumer thread only; the pointee stays valid and
  // unchanged until that thread's next call. Never blocks, locks or allocates.
  const Sample<Msg>* latest() { return slot_.read(); }

  uint64_t delivered() const { return delivered_.load(std::memory_order_relaxed); }
  DropCounts drops() const { return drops_.snapshot(); }

  std::size_t matched_writers() const { return raw_.matched_writers(); }
  bool wait_for_writers(std::size_t n, std::chrono::milliseconds timeout) const {
    return raw_.wait_for_writers(n, timeout);
  }

 private:
  // Listener thread only. Decodes straight into the slot's back buffer, which is published only
  // when every check passed, so a dropped sample never becomes visible.
  void on_envelope(const EnvelopeHeader& h, int64_t recv_ns, std::span<const std::byte> payload) {
    if (options_.seat && h.seat != *options_.seat) return;
    Sample<Msg>& s = slot_.back();
    if (const auto reason = decode_payload(h, payload, s.msg)) {
      drops_.count(*reason);
      return;
    }
    s.header = h;
    s.recv_stamp_ns = recv_ns;
    if (options_.on_sample) options_.on_sample(s);
    delivered_.fetch_add(1, std::memory_order_relaxed);
    slot_.publish();
  }

  Options options_;
  concurrency::TripleBuffer<Sample<Msg>> slot_;
  DropCounters drops_;
  std::atomic<uint64_t> delivered_{0};
  RawReader raw_;  // last: created after, destroyed before, everything the listener touches
};

}  // namespace hvss::transport
