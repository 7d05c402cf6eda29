#include "common/transport/raw_endpoint.h"

#include <thread>

#include "common/transport/clock.h"
#include "common/transport/dds_entity.h"
#include "common/transport/dds_handoff.h"
#include "common/transport/delayed_delivery.h"
#include "hvss_envelope.h"

namespace hvss::transport {

using detail::Entity;

namespace {

template <class Pred>
bool poll_until(Pred pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// The line of one endpoint of `kind` for a participant's impairment (link_impairment.h).
netsim::DelayLineConfig topic_line(const netsim::DelayLineConfig& c, Kind kind) {
  return netsim::for_topic(c, static_cast<uint32_t>(kind), kind_info(kind).qos.reliable);
}

WriteStatus write_envelope(dds_entity_t writer, const EnvelopeHeader& header,
                           std::span<const std::byte> payload) {
  hvss_Envelope env{};
  env.seat = header.seat;
  env.seq = header.seq;
  env.send_stamp_ns = header.send_stamp_ns != 0 ? header.send_stamp_ns : monotonic_ns();
  env.kind = header.kind;
  env.payload._length = static_cast<uint32_t>(payload.size());
  env.payload._maximum = env.payload._length;
  // dds_write only reads the buffer and _release=false tells Cyclone it does not own it.
  env.payload._buffer = const_cast<uint8_t*>(reinterpret_cast<const uint8_t*>(payload.data()));
  env.payload._release = false;
  return dds_write(writer, &env) == DDS_RETCODE_OK ? WriteStatus::kOk : WriteStatus::kDdsError;
}

}  // namespace

struct RawWriter::Impl {
  std::shared_ptr<Participant::Impl> participant;  // keeps publisher and topic alive
  Kind kind;
  Entity writer;
  std::unique_ptr<DelayedDelivery> delayed;  // last: its thread writes through `writer`
};

RawWriter::RawWriter(const Participant& participant, Kind kind, int32_t ownership_strength)
    : impl_(std::make_unique<Impl>(Impl{participant.impl(), kind, {}, {}})) {
  const auto& options = impl_->participant->options;
  dds_qos_t* qos = detail::make_qos(kind, options.ignore_own_samples);
  if (kind_info(kind).qos.exclusive_ownership) dds_qset_ownership_strength(qos, ownership_strength);
  const dds_entity_t w =
      dds_create_writer(impl_->participant->publisher.get(),
                        impl_->participant->topics[kind_index(kind)].get(), qos, nullptr);
  dds_delete_qos(qos);
  impl_->writer = Entity(detail::check(w, "dds_create_writer"));
  if (const auto& out = options.impairment.outbound) {
    const dds_entity_t entity = impl_->writer.get();
    impl_->delayed = std::make_unique<DelayedDelivery>(
        topic_line(*out, kind), [entity](const EnvelopeHeader& h, std::span<const std::byte> p) {
          return write_envelope(entity, h, p) == WriteStatus::kOk;
        });
  }
}

RawWriter::~RawWriter() = default;
RawWriter::RawWriter(RawWriter&&) noexcept = default;
RawWriter& RawWriter::operator=(RawWriter&&) noexcept = default;

WriteStatus RawWriter::write(const EnvelopeHeader& header, std::span<const std::byte> payload) {
  if (payload.size() > kind_info(impl_->kind).max_payload_bytes) return WriteStatus::kTooLarge;
  if (impl_->delayed) {
    // Impaired link: the envelope keeps the time the application wrote it; a message the line
    // loses is, as on a real lossy link, sent as far as the writer knows.
    EnvelopeHeader stamped = header;
    if (stamped.send_stamp_ns == 0) stamped.send_stamp_ns = monotonic_ns();
    const auto r = impl_->delayed->submit(stamped, payload);
    return r == netsim::PushResult::full || r == netsim::PushResult::too_large
               ? WriteStatus::kDdsError
               : WriteStatus::kOk;
  }
  return write_envelope(impl_->writer.get(), header, payload);
}

Kind RawWriter::kind() const { return impl_->kind; }

std::size_t RawWriter::matched_readers() const {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(impl_->writer.get(), &st) < 0) return 0;
  return st.current_count;
}

bool RawWriter::wait_for_readers(std::size_t n, std::chrono::milliseconds timeout) const {
  return poll_until([&] { return matched_readers() >= n; }, timeout);
}

bool RawWriter::wait_for_acks(std::chrono::milliseconds timeout) const {
  return dds_wait_for_acks(impl_->writer.get(), DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
}

struct RawReader::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Kind kind;
  Handler handler;
  std::unique_ptr<DelayedDelivery> delayed;  // set: samples reach `handler` through it
  Entity reader;  // last: deleted first, which waits for a listener call in progress

  // Cyclone's listener thread; arg is this Impl, which outlives the reader entity.
  static void on_data_available(dds_entity_t rd, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    handoff_received(self);  // built on the constructing thread (see dds_handoff.h)
    constexpr int kBatch = 16;
    void* samples[kBatch];
    dds_sample_info_t infos[kBatch];
    for (;;) {
      samples[0] = nullptr;  // null first pointer = loan Cyclone's buffers (no copy here)
      const dds_return_t n = dds_take(rd, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      const int64_t now = monotonic_ns();
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;  // instance state changes (e.g. writer gone)
        const auto* env = static_cast<const hvss_Envelope*>(samples[i]);
        const EnvelopeHeader h{env->seat, env->seq, env->send_stamp_ns, env->kind};
        const std::span<const std::byte> payload(
            reinterpret_cast<const std::byte*>(env->payload._buffer), env->payload._length);
        if (self->delayed)
          self->delayed->submit(h, payload);
        else
          self->handler(h, now, payload);
      }
      dds_return_loan(rd, samples, n);
      if (n < kBatch) break;
    }
    handoff_sent(self);  // to the next call, and to the destructor after dds_delete
  }
};

RawReader::RawReader(const Participant& participant, Kind kind, Handler handler)
    : impl_(std::make_unique<Impl>(Impl{participant.impl(), kind, std::move(handler), {}, {}})) {
  const auto& options = impl_->participant->options;
  if (const auto& in = options.impairment.inbound) {
    // Delivered on the line's thread, stamped when delivered: the receive stamp includes the
    // injected delay, as it would on a slow link.
    Impl* self = impl_.get();
    impl_->delayed = std::make_unique<DelayedDelivery>(
        topic_line(*in, kind), [self](const EnvelopeHeader& h, std::span<const std::byte> p) {
          self->handler(h, monotonic_ns(), p);
          return true;
        });
  }
  handoff_sent(impl_.get());  // to the listener calls on Cyclone's threads
  dds_listener_t* listener = dds_create_listener(impl_.get());
  dds_lset_data_available(listener, &Impl::on_data_available);
  dds_qos_t* qos = detail::make_qos(kind, options.ignore_own_samples);
  const dds_entity_t r =
      dds_create_reader(impl_->participant->subscriber.get(),
                        impl_->participant->topics[kind_index(kind)].get(), qos, listener);
  dds_delete_qos(qos);
  dds_delete_listener(listener);  // the reader keeps its own copy
  impl_->reader = Entity(detail::check(r, "dds_create_reader"));
}

RawReader::~RawReader() {
  if (!impl_) return;
  impl_->reader.reset();  // waits for a listener call in progress
  handoff_received(impl_.get());
}

Kind RawReader::kind() const { return impl_->kind; }

std::size_t RawReader::matched_writers() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(impl_->reader.get(), &st) < 0) return 0;
  return st.current_count;
}

bool RawReader::wait_for_writers(std::size_t n, std::chrono::milliseconds timeout) const {
  return poll_until([&] { return matched_writers() >= n; }, timeout);
}

const char* to_string(WriteStatus s) {
  switch (s) {
    case WriteStatus::kOk:
      return "ok";
    case WriteStatus::kTooLarge:
      return "too_large";
    case WriteStatus::kInvalid:
      return "invalid";
    case WriteStatus::kSerializeFailed:
      return "serialize_failed";
    case WriteStatus::kDdsError:
      return "dds_error";
  }
  return "?";
}

}  // namespace hvss::transport
