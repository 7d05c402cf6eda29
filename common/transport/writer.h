#pragma once
// Typed writer of one wire message kind (topics.h): serialises a protobuf message into the
// envelope's payload. Not thread-safe (one buffer per writer); one writer per sending thread.

#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "common/transport/clock.h"
#include "common/transport/codec.h"
#include "common/transport/raw_endpoint.h"

namespace hvss::transport {

template <WireMessage Msg>
class Writer {
 public:
  static constexpr Kind kKind = MessageKind<Msg>::value;

  explicit Writer(const Participant& participant, int32_t ownership_strength = 0)
      : raw_(participant, kKind, ownership_strength) {}

  // seat: the instance key (seat; object id for MeshKeyframe/MeshDelta; 0 for SessionStatus).
  // Stamps kWireVersion and the send time (CLOCK_MONOTONIC). A message readers would drop
  // (non-finite value, key mismatch, bad sizes) is refused with kInvalid rather than sent.
  // Allocates only when a message is larger than any before. Never call from a Reader callback.
  WriteStatus write(uint32_t seat, uint64_t seq, const Msg& msg) {
    const EnvelopeHeader h{seat, seq, 0, static_cast<uint32_t>(kKind)};
    if (!all_finite(msg) || check_structure(msg, h)) return WriteStatus::kInvalid;
    if (!encode_payload(msg, buf_)) return WriteStatus::kSerializeFailed;
    EnvelopeHeader stamped = h;
    stamped.send_stamp_ns = monotonic_ns();
    return raw_.write(stamped, std::as_bytes(std::span<const char>(buf_)));
  }

  std::size_t matched_readers() const { return raw_.matched_readers(); }
  bool wait_for_readers(std::size_t n, std::chrono::milliseconds timeout) const {
    return raw_.wait_for_readers(n, timeout);
  }

 private:
  RawWriter raw_;
  std::string buf_;
};

}  // namespace hvss::transport
