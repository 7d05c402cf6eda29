#include "common/netsim/delay_line.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hvss::netsim {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("DelayLineConfig: " + what);
}

bool probability(double p) { return std::isfinite(p) && p >= 0 && p <= 1; }

}  // namespace

void validate(const DelayLineConfig& c) {
  require(std::isfinite(c.delay_s) && c.delay_s >= 0, "delay_s must be finite and >= 0");
  require(c.delay_s < 3600, "delay_s must be below an hour");
  require(c.capacity >= 1 && c.capacity <= std::numeric_limits<std::uint32_t>::max(),
          "capacity must be >= 1");
  require(
      c.max_message_bytes >= 1 && c.max_message_bytes <= std::numeric_limits<std::uint32_t>::max(),
      "max_message_bytes must be >= 1");
  require(c.max_message_bytes <= (std::size_t{1} << 30) / c.capacity,
          "capacity * max_message_bytes must stay below 1 GiB");

  const auto& j = c.jitter;
  require(std::isfinite(j.stddev_s) && j.stddev_s >= 0, "jitter.stddev_s must be finite and >= 0");
  require(std::isfinite(j.mean_s), "jitter.mean_s must be finite");
  switch (j.distribution) {
    case Jitter::none:
      require(j.stddev_s == 0 && j.mean_s == 0,
              "jitter parameters set but jitter.distribution is none");
      break;
    case Jitter::uniform:
      require(j.mean_s == 0, "jitter.mean_s is for the lognormal distribution only");
      // U[-a, a] with a > delay would need negative delays: refused rather than silently skewed.
      require(std::sqrt(3.0) * j.stddev_s <= c.delay_s + 1e-12,
              "uniform jitter half-width sqrt(3)*stddev_s exceeds delay_s");
      break;
    case Jitter::normal:
      require(j.mean_s == 0, "jitter.mean_s is for the lognormal distribution only");
      break;
    case Jitter::lognormal:
      require(j.mean_s > 0, "lognormal jitter needs jitter.mean_s > 0");
      break;
  }

  const auto& l = c.loss;
  switch (l.model) {
    case Loss::none:
      require(l.probability == 0, "loss.probability set but loss.model is none");
      break;
    case Loss::bernoulli:
      require(probability(l.probability), "loss.probability must be in [0, 1]");
      break;
    case Loss::gilbert_elliott:
      require(probability(l.p_good_to_bad), "loss.p_good_to_bad must be in [0, 1]");
      require(probability(l.p_bad_to_good), "loss.p_bad_to_good must be in [0, 1]");
      require(probability(l.loss_in_good), "loss.loss_in_good must be in [0, 1]");
      require(probability(l.loss_in_bad), "loss.loss_in_bad must be in [0, 1]");
      require(l.p_good_to_bad == 0 || l.p_bad_to_good > 0,
              "loss.p_bad_to_good must be > 0 (the bad state would never end)");
      require(l.probability == 0, "loss.probability is for the bernoulli model");
      break;
  }

  if (c.trace) {
    require(!c.trace->delay_ns.empty(), "trace has no delays");
    require(c.delay_s == 0 && j.distribution == Jitter::none && l.model == Loss::none,
            "trace replaces delay_s, jitter and loss: leave them unset");
    for (const auto d : c.trace->delay_ns)
      require(d >= 0 || d == DelayTrace::kLost, "trace delays must be >= 0 or lost");
  }
}

DelayLine::DelayLine(DelayLineConfig config)
    : config_((validate(config), std::move(config))),
      delay_ns_(std::llround(config_.delay_s * 1e9)),
      jitter_rng_(config_.seed, 1),
      loss_rng_(config_.seed, 2) {
  if (config_.jitter.distribution == Jitter::lognormal) {
    const double m = config_.jitter.mean_s, sd = config_.jitter.stddev_s;
    lognormal_s_ = std::sqrt(std::log1p(sd * sd / (m * m)));
    lognormal_mu_ = std::log(m) - 0.5 * lognormal_s_ * lognormal_s_;
  }
  pool_.resize(config_.capacity * config_.max_message_bytes);
  free_.reserve(config_.capacity);
  for (std::size_t i = config_.capacity; i-- > 0;) free_.push_back(static_cast<std::uint32_t>(i));
  heap_.reserve(config_.capacity);
}

bool DelayLine::draw_lost() noexcept {
  const auto& l = config_.loss;
  switch (l.model) {
    case Loss::none:
      return false;
    case Loss::bernoulli:
      return loss_rng_.bernoulli(l.probability);
    case Loss::gilbert_elliott: {
      // Lost in the state the message finds, then one step of the chain.
      const bool lost = loss_rng_.bernoulli(bad_state_ ? l.loss_in_bad : l.loss_in_good);
      bad_state_ = loss_rng_.bernoulli(bad_state_ ? 1.0 - l.p_bad_to_good : l.p_good_to_bad);
      return lost;
    }
  }
  return false;
}

std::int64_t DelayLine::draw_delay_ns() noexcept {
  const auto& j = config_.jitter;
  double jitter_s = 0;
  switch (j.distribution) {
    case Jitter::none:
      return delay_ns_;
    case Jitter::uniform:
      jitter_s = std::sqrt(3.0) * j.stddev_s * (2.0 * jitter_rng_.uniform() - 1.0);
      break;
    case Jitter::normal:
      jitter_s = j.stddev_s * jitter_rng_.normal();
      break;
    case Jitter::lognormal:
      jitter_s = std::exp(lognormal_mu_ + lognormal_s_ * jitter_rng_.normal());
      break;
  }
  const std::int64_t d = delay_ns_ + std::llround(jitter_s * 1e9);
  if (d < 0) {
    ++stats_.clamped;
    return 0;
  }
  return d;
}

PushResult DelayLine::push(std::int64_t now_ns, std::span<const std::byte> message) noexcept {
  now_ns_ = std::max(now_ns_, now_ns);
  ++stats_.pushed;
  const std::uint64_t seq = ++seq_;
  // Loss and delay are drawn for every message, whatever happens to it next, so that the random
  // sequence (and with it every later message's fate) does not depend on capacity or sizes.
  bool lost = false;
  std::int64_t delay = 0;
  if (config_.trace) {
    const auto& d = config_.trace->delay_ns;
    delay = d[trace_index_];
    trace_index_ = (trace_index_ + 1) % d.size();
    lost = delay == DelayTrace::kLost;
  } else {
    lost = draw_lost();
    delay = draw_delay_ns();
  }
  if (message.size() > config_.max_message_bytes) {
    ++stats_.refused;
    return PushResult::too_large;
  }
  if (lost) {
    ++stats_.lost;
    return PushResult::lost;
  }
  if (free_.empty()) {
    ++stats_.refused;
    return PushResult::full;
  }
  std::int64_t deliver = now_ns_ + delay;
  if (config_.order == Order::fifo) deliver = std::max(deliver, last_deliver_ns_);
  last_deliver_ns_ = std::max(last_deliver_ns_, deliver);

  const std::uint32_t slot = free_.back();
  free_.pop_back();
  if (!message.empty())
    std::memcpy(pool_.data() + std::size_t{slot} * config_.max_message_bytes, message.data(),
                message.size());
  heap_.push_back({deliver, seq, now_ns_, slot, static_cast<std::uint32_t>(message.size())});
  std::push_heap(heap_.begin(), heap_.end(), later);
  return PushResult::queued;
}

std::optional<Delivery> DelayLine::pop_ready(std::int64_t now_ns) noexcept {
  now_ns_ = std::max(now_ns_, now_ns);
  if (heap_.empty() || heap_.front().deliver_ns > now_ns_) return std::nullopt;
  std::pop_heap(heap_.begin(), heap_.end(), later);
  const Entry e = heap_.back();
  heap_.pop_back();
  free_.push_back(e.slot);
  ++stats_.delivered;
  if (e.seq < max_delivered_seq_)
    ++stats_.reordered;
  else
    max_delivered_seq_ = e.seq;
  return Delivery{e.seq,
                  e.send_ns,
                  e.deliver_ns,
                  {pool_.data() + std::size_t{e.slot} * config_.max_message_bytes, e.size}};
}

std::optional<std::int64_t> DelayLine::next_delivery_ns() const noexcept {
  if (heap_.empty()) return std::nullopt;
  return heap_.front().deliver_ns;
}

}  // namespace hvss::netsim
