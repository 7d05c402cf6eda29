#pragma once
// A deterministic delay line for messages on a virtual clock (netem is compiled out of these
// kernels, so latency is injected in the application). Messages go in with push(now, bytes) and
// come out with pop_ready(now) once their delivery time has come. Everything is decided at push
// time from the configuration and the seed, so a run replays exactly:
//
//   delivery = send + delay + J          (J: jitter, drawn per message; the sum is kept >= 0)
//   lost?    = loss model                (Bernoulli, or Gilbert–Elliott for bursts)
//   FIFO     : delivery = max(delivery, previous delivery) -- a message never overtakes the one
//              sent before it (a queue on a link); allow_reorder: each message keeps its own
//              delivery time, so jitter larger than the send interval reorders (UDP over paths).
//   trace    : delay and loss come from a recorded per-message trace instead (delay_trace.h).
// The jitter and loss models are stated above JitterConfig.
//
// Bounded memory: `capacity` messages of at most `max_message_bytes` each, all allocated in the
// constructor. push() and pop_ready() are noexcept and never allocate; a full line or an
// oversized message is refused and counted, never grown. Time is integer nanoseconds on the
// caller's clock (virtual or CLOCK_MONOTONIC); it must not go backwards (an earlier `now` is
// treated as the latest one seen). One thread at a time (a plain value type; no locking).

#include "common/netsim/delay_trace.h"
#include "common/netsim/random.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <type_traits>
#include <vector>

namespace hvss::netsim {

enum class Jitter { none, uniform, normal, lognormal };
enum class Loss { none, bernoulli, gilbert_elliott };
enum class Order { fifo, allow_reorder };

// Jitter distributions, all given by the standard deviation sigma of J:
//   uniform   J ~ U[-a, a], a = sqrt(3) sigma        (mean 0; a <= delay is required)
//   normal    J ~ N(0, sigma^2)                      (mean 0; delivery clamped to >= send, counted)
//   lognormal J ~ LogNormal with mean m and std sigma: s^2 = ln(1 + sigma^2/m^2), mu = ln m - s^2/2
//             (J > 0 always; the heavy tail of a loaded network, m = jitter.mean_s)
// Gilbert–Elliott (Gilbert 1960; Elliott 1963): a two-state Markov chain stepped once per message.
// The message is lost with probability loss_in_good / loss_in_bad in the state it finds, then the
// state moves good->bad with p_good_to_bad (p) and bad->good with p_bad_to_good (r). Stationary
// P(bad) = p / (p + r); the bad state lasts a geometric number of messages with mean 1 / r. With
// loss_in_good = 0 and loss_in_bad = 1 (Gilbert's model) the loss rate is p / (p + r) and loss
// bursts have mean length 1 / r.
struct JitterConfig {
  Jitter distribution = Jitter::none;
  double stddev_s = 0;  // sigma of J, s
  double mean_s = 0;    // lognormal only: mean of J, s (> 0)
};

struct LossConfig {
  Loss model = Loss::none;
  double probability = 0;  // bernoulli: P(lost) per message
  // gilbert_elliott (see above)
  double p_good_to_bad = 0;
  double p_bad_to_good = 1;  // > 0 when p_good_to_bad > 0: a bad state that never ends is refused
  double loss_in_good = 0;
  double loss_in_bad = 1;
};

struct DelayLineConfig {
  double delay_s = 0;  // fixed one-way delay, s
  JitterConfig jitter;
  LossConfig loss;
  Order order = Order::fifo;
  std::uint64_t seed = 1;
  std::optional<DelayTrace> trace;  // set: replaces delay, jitter and loss (which must be off)
  std::size_t capacity = 1024;      // messages in flight
  std::size_t max_message_bytes = 4096;
};

// Throws std::invalid_argument naming the field for a configuration the line cannot honour.
void validate(const DelayLineConfig& config);

enum class PushResult { queued, lost, full, too_large };

struct Delivery {
  std::uint64_t seq = 0;  // 1, 2, ... in push order (lost and refused messages take a number too)
  std::int64_t send_ns = 0;
  std::int64_t deliver_ns = 0;       // when it became ready (<= the pop's now)
  std::span<const std::byte> bytes;  // valid until the next push()
};

struct DelayLineStats {
  std::uint64_t pushed = 0;     // every push() call
  std::uint64_t lost = 0;       // by the loss model or the trace
  std::uint64_t refused = 0;    // line full or message too large
  std::uint64_t delivered = 0;  // popped
  std::uint64_t reordered = 0;  // delivered after a message pushed later than it
  std::uint64_t clamped = 0;    // normal jitter would have delivered before the send
};

class DelayLine {
 public:
  explicit DelayLine(DelayLineConfig config);  // validate()s, then allocates everything

  PushResult push(std::int64_t now_ns, std::span<const std::byte> message) noexcept;
  // The next message whose delivery time is <= now (earliest first, ties in push order), or none.
  std::optional<Delivery> pop_ready(std::int64_t now_ns) noexcept;
  // Delivery time of the next message, if any is in flight (to step a virtual clock to it).
  std::optional<std::int64_t> next_delivery_ns() const noexcept;

  std::size_t in_flight() const noexcept { return heap_.size(); }
  const DelayLineStats& stats() const noexcept { return stats_; }
  const DelayLineConfig& config() const noexcept { return config_; }

 private:
  struct Entry {
    std::int64_t deliver_ns;
    std::uint64_t seq;
    std::int64_t send_ns;
    std::uint32_t slot;
    std::uint32_t size;
  };
  // Min-heap order on (deliver_ns, seq) for std::push_heap, which builds a max-heap.
  static bool later(const Entry& a, const Entry& b) noexcept {
    return a.deliver_ns != b.deliver_ns ? a.deliver_ns > b.deliver_ns : a.seq > b.seq;
  }
  bool draw_lost() noexcept;
  std::int64_t draw_delay_ns() noexcept;

  DelayLineConfig config_;
  std::int64_t delay_ns_;
  double lognormal_mu_ = 0, lognormal_s_ = 0;
  Random jitter_rng_, loss_rng_;
  bool bad_state_ = false;  // Gilbert–Elliott channel state
  std::size_t trace_index_ = 0;
  std::int64_t now_ns_ = 0;
  std::int64_t last_deliver_ns_ = 0;  // FIFO: the latest delivery time handed out
  std::uint64_t seq_ = 0;
  std::uint64_t max_delivered_seq_ = 0;
  std::vector<std::byte> pool_;      // capacity * max_message_bytes
  std::vector<std::uint32_t> free_;  // free slots (a stack)
  std::vector<Entry> heap_;          // in flight
  DelayLineStats stats_;
};

// The same line for one trivially copyable payload type (servo::Feedback, servo::ToolCommand):
// each message is the value's bytes.
template <class T>
requires std::is_trivially_copyable_v<T> && std::is_default_constructible_v<T>
class TypedDelayLine {
 public:
  explicit TypedDelayLine(DelayLineConfig config) : line_(with_size(std::move(config))) {}

  PushResult push(std::int64_t now_ns, const T& value) noexcept {
    return line_.push(now_ns, std::as_bytes(std::span<const T, 1>(&value, 1)));
  }
  std::optional<T> pop_ready(std::int64_t now_ns) noexcept {
    const auto d = line_.pop_ready(now_ns);
    if (!d) return std::nullopt;
    T value;
    std::memcpy(&value, d->bytes.data(), sizeof(T));
    return value;
  }
  std::optional<std::int64_t> next_delivery_ns() const noexcept { return line_.next_delivery_ns(); }
  const DelayLine& line() const noexcept { return line_; }

 private:
  static DelayLineConfig with_size(DelayLineConfig c) {
    c.max_message_bytes = sizeof(T);
    return c;
  }
  DelayLine line_;
};

}  // namespace hvss::netsim
