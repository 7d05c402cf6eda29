#include "client/network/client_network.h"

#include "common/stats/log_histogram.h"
#include "common/transport/clock.h"
#include "common/transport/participant.h"
#include "common/transport/reader.h"
#include "common/transport/wire_values.h"
#include "common/transport/writer.h"

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <optional>
#include <random>

#include <spdlog/spdlog.h>

namespace hvss::client {
namespace {

// Send times are kept for the last kSendSlots command seqs (1 s at 1 kHz): a feedback echoing an
// older seq has no round trip (it cannot happen with a live server).
constexpr std::size_t kSendSlots = 1024;

uint64_t random_client_id() {
  std::random_device device;
  std::uniform_int_distribution<uint64_t> any(1, UINT64_MAX);
  return any(device);
}

}  // namespace

struct ClientNetwork::Impl {
  Impl(const ClientNetworkOptions& o, uint64_t id)
      : domain(o.domain, o.dds),
        participant(domain, o.session, {.impairment = o.impairment}),
        commands(participant, o.ownership_strength),
        client_id(id) {}

  // Listener thread: the only writer of `feedback` and of the round-trip samples.
  void on_feedback(const transport::Sample<v1::Feedback>& s) {
    const uint64_t driver = s.msg.driver_client_id();
    const bool ours = driver == 0 || driver == client_id;
    if (!ours) {
      not_ours.fetch_add(1, std::memory_order_relaxed);
      if (driving.exchange(false, std::memory_order_relaxed)) {
        takeovers.fetch_add(1, std::memory_order_relaxed);
      }
      return;
    }
    driving.store(true, std::memory_order_relaxed);
    feedback->publish(transport::feedback(s.msg, s.header.seq, s.recv_stamp_ns));
    const uint64_t seq = s.msg.command_seq();
    if (seq == 0 || seq == last_echoed) return;  // nothing echoed yet, or already measured
    last_echoed = seq;
    const std::size_t i = seq % kSendSlots;
    if (sent_seq[i].load(std::memory_order_acquire) != seq) return;
    const int64_t rtt = s.recv_stamp_ns - sent_ns[i].load(std::memory_order_relaxed);
    round_trips.fetch_add(1, std::memory_order_relaxed);
    last_round_trip_ns.store(rtt, std::memory_order_relaxed);
    round_trip_us.add(static_cast<double>(rtt) * 1e-3);
  }

  transport::Domain domain;
  transport::Participant participant;
  transport::Writer<v1::ToolCommand> commands;  // network thread only
  concurrency::TripleBuffer<servo::Feedback>* feedback = nullptr;
  // Written by the network thread (time first, then seq with release), read by the listener.
  std::array<std::atomic<int64_t>, kSendSlots> sent_ns{};
  std::array<std::atomic<uint64_t>, kSendSlots> sent_seq{};
  uint64_t last_echoed = 0;           // listener thread
  stats::LogHistogram round_trip_us;  // listener thread; read after the reader is gone
  std::atomic<uint64_t> round_trips{0};
  std::atomic<int64_t> last_round_trip_ns{0};  // listener -> network thread (sent with commands)
  uint64_t client_id;
  std::atomic<bool> driving{false};  // listener: the last feedback was for our commands
  std::atomic<uint64_t> not_ours{0}, takeovers{0};
  uint64_t sent = 0, coalesced = 0, write_failures = 0;  // network thread; read after join
  // Last member: destroyed first, so no callback runs into the members above. Created in start()
  // because the callback needs the servo loop's buffer.
  std::optional<transport::Reader<v1::Feedback>> reader;
};

ClientNetwork::ClientNetwork(const ClientNetworkOptions& options)
    : options_(options),
      client_id_(options.client_id != 0 ? options.client_id : random_client_id()),
      impl_(std::make_unique<Impl>(options, client_id_)),
      ring_(options.ring_capacity) {}

ClientNetwork::~ClientNetwork() { stop(); }

bool ClientNetwork::wait_for_server(std::chrono::milliseconds timeout) const {
  return impl_->commands.wait_for_readers(1, timeout);
}

void ClientNetwork::start(concurrency::TripleBuffer<servo::Feedback>& feedback) {
  impl_->feedback = &feedback;
  Impl* impl = impl_.get();
  impl_->reader.emplace(
      impl_->participant,
      transport::Reader<v1::Feedback>::Options{
          .seat = options_.seat, .on_sample = [impl](const auto& s) { impl->on_feedback(s); }});
  thread_ = std::thread([this] { network_thread(); });
}

void ClientNetwork::stop() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
  if (impl_->reader) {
    last_feedback_ = impl_->reader->delivered();
    last_feedback_drops_ = impl_->reader->drops().total();
    impl_->reader.reset();  // waits for a callback in progress
  }
}

void ClientNetwork::publish(const servo::ToolCommand& command) noexcept {
  if (!ring_.try_push(command)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void ClientNetwork::network_thread() {
  v1::ToolCommand msg;  // reused: no allocation per command
  msg.set_seat(options_.seat);
  msg.set_client_id(client_id_);
  msg.mutable_orientation()->set_w(1.0);  // the sphere tool's orientation does not matter yet
  msg.set_injected_delay_s(netsim::round_trip_delay_s(options_.impairment));
  msg.set_ownership_strength(options_.ownership_strength);
  servo::ToolCommand c, newest;
  uint64_t takeovers_logged = 0;
  const timespec poll{0, static_cast<long>(std::chrono::nanoseconds(kPollPeriod).count())};
  while (!stop_.load(std::memory_order_relaxed)) {
    bool have = false;
    while (ring_.try_pop(c)) {
      if (have) ++impl_->coalesced;
      newest = c;
      have = true;
    }
    if (have) {
      transport::to_wire(newest, msg);
      msg.set_round_trip_s(
          static_cast<double>(impl_->last_round_trip_ns.load(std::memory_order_relaxed)) * 1e-9);
      const std::size_t i = newest.seq % kSendSlots;
      impl_->sent_ns[i].store(transport::monotonic_ns(), std::memory_order_relaxed);
      impl_->sent_seq[i].store(newest.seq, std::memory_order_release);
      if (impl_->commands.write(options_.seat, newest.seq, msg) == transport::WriteStatus::kOk) {
        ++impl_->sent;
      } else {
        ++impl_->write_failures;
      }
    }
    // The network thread may log (the servo thread never does): a takeover, once each.
    if (const uint64_t t = impl_->takeovers.load(std::memory_order_relaxed); t > takeovers_logged) {
      takeovers_logged = t;
      spdlog::warn("seat {} is driven by another client now (taken over): force fades out",
                   options_.seat);
    }
    nanosleep(&poll, nullptr);
  }
}

const transport::Participant& ClientNetwork::participant() const { return impl_->participant; }

ClientNetworkStats ClientNetwork::stats() const {
  ClientNetworkStats s;
  s.commands_sent = impl_->sent;
  s.commands_coalesced = impl_->coalesced;
  s.commands_dropped = dropped_.load(std::memory_order_relaxed);
  s.write_failures = impl_->write_failures;
  s.feedback_received = impl_->reader ? impl_->reader->delivered() : last_feedback_;
  s.feedback_dropped = impl_->reader ? impl_->reader->drops().total() : last_feedback_drops_;
  s.round_trips = impl_->round_trips.load(std::memory_order_relaxed);
  s.feedback_not_ours = impl_->not_ours.load(std::memory_order_relaxed);
  s.takeovers = impl_->takeovers.load(std::memory_order_relaxed);
  s.client_id = client_id_;
  const auto& rt = impl_->round_trip_us;
  s.round_trip_us_median = rt.quantile(0.5);
  s.round_trip_us_p99 = rt.quantile(0.99);
  s.round_trip_us_max = rt.max();
  return s;
}

}  // namespace hvss::client
