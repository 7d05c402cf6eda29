#include "common/transport/raw_endpoint.h"

#include <thread>

#include "common/transport/clock.h"
#include "common/transport/dds_entity.h"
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

}  // namespace

struct RawWriter::Impl {
  std::shared_ptr<Participant::Impl> participant;  // keeps publisher and topic alive
  Kind kind;
  Entity writer;
};

RawWriter::RawWriter(const Participant& participant, Kind kind, int32_t ownership_strength)
    : impl_(std::make_unique<Impl>(Impl{participant.impl(), kind, {}})) {
  dds_qos_t* qos = detail::make_qos(kind);
  if (kind_info(kind).qos.exclusive_ownership) dds_qset_ownership_strength(qos, ownership_strength);
  const dds_entity_t w =
      dds_create_writer(impl_->participant->publisher.get(),
                        impl_->participant->topics[kind_index(kind)].get(), qos, nullptr);
  dds_delete_qos(qos);
  impl_->writer = Entity(detail::check(w, "dds_create_writer"));
}

RawWriter::~RawWriter() = default;
RawWriter::RawWriter(RawWriter&&) noexcept = default;
RawWriter& RawWriter::operator=(RawWriter&&) noexcept = default;

WriteStatus RawWriter::write(const EnvelopeHeader& header, std::span<const std::byte> payload) {
  if (payload.size() > kind_info(impl_->kind).max_payload_bytes) return WriteStatus::kTooLarge;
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
  return dds_write(impl_->writer.get(), &env) == DDS_RETCODE_OK ? WriteStatus::kOk
                                                                : WriteStatus::kDdsError;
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

struct RawReader::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Kind kind;
  Handler handler;
  Entity reader;  // last: deleted first, which waits for a listener call in progress

  // Cyclone's listener thread; arg is this Impl, which outlives the reader entity.
  static void on_data_available(dds_entity_t rd, void* arg) {
    auto* self = static_cast<Impl*>(arg);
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
        self->handler(
            h, now,
            std::span<const std::byte>(reinterpret_cast<const std::byte*>(env->payload._buffer),
                                       env->payload._length));
      }
      dds_return_loan(rd, samples, n);
      if (n < kBatch) break;
    }
  }
};

RawReader::RawReader(const Participant& participant, Kind kind, Handler handler)
    : impl_(std::make_unique<Impl>(Impl{participant.impl(), kind, std::move(handler), {}})) {
  dds_listener_t* listener = dds_create_listener(impl_.get());
  dds_lset_data_available(listener, &Impl::on_data_available);
  dds_qos_t* qos = detail::make_qos(kind);
  const dds_entity_t r =
      dds_create_reader(impl_->participant->subscriber.get(),
                        impl_->participant->topics[kind_index(kind)].get(), qos, listener);
  dds_delete_qos(qos);
  dds_delete_listener(listener);  // the reader keeps its own copy
  impl_->reader = Entity(detail::check(r, "dds_create_reader"));
}

RawReader::~RawReader() {
  if (impl_) impl_->reader.reset();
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
