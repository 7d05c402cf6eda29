#include "common/transport/delayed_delivery.h"

#include "common/transport/clock.h"

#include <chrono>

namespace hvss::transport {

DelayedDelivery::DelayedDelivery(netsim::DelayLineConfig config, Deliver deliver)
    : deliver_(std::move(deliver)), line_([&config] {
        config.max_message_bytes = 1;  // the line only schedules; payloads live in pending_
        return std::move(config);
      }()) {
  thread_ = std::thread([this] { run(); });
}

DelayedDelivery::~DelayedDelivery() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

netsim::PushResult DelayedDelivery::submit(const EnvelopeHeader& header,
                                           std::span<const std::byte> payload) {
  netsim::PushResult result;
  {
    std::lock_guard lock(mutex_);
    result = line_.push(monotonic_ns(), {});
    if (result == netsim::PushResult::queued) {
      // The line numbers messages 1, 2, ... in push order: this one is the count so far.
      pending_.emplace(line_.stats().pushed,
                       Pending{header, std::vector<std::byte>(payload.begin(), payload.end())});
    }
  }
  if (result == netsim::PushResult::queued) wake_.notify_one();
  return result;
}

DelayedDeliveryStats DelayedDelivery::stats() const {
  std::lock_guard lock(mutex_);
  return {line_.stats(), failed_, stop_ ? pending_.size() : 0};
}

void DelayedDelivery::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    const auto next = line_.next_delivery_ns();
    if (!next) {
      wake_.wait(lock);
      continue;
    }
    const std::int64_t now = monotonic_ns();
    if (*next > now) {
      // steady_clock is CLOCK_MONOTONIC on Linux (libstdc++), the clock of the line's stamps.
      wake_.wait_for(lock, std::chrono::nanoseconds(*next - now));
      continue;
    }
    const auto d = line_.pop_ready(now);
    if (!d) continue;
    auto it = pending_.find(d->seq);
    if (it == pending_.end()) continue;
    Pending p = std::move(it->second);
    pending_.erase(it);
    lock.unlock();  // deliver without the lock: submit() must never wait for a DDS write
    const bool ok = deliver_(p.header, p.payload);
    lock.lock();
    if (!ok) ++failed_;
  }
}

}  // namespace hvss::transport
