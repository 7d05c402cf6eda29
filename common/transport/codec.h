#pragma once
// Payload encoding and the checks every received message must pass before delivery. Pure
// functions, no DDS: the unit tests exercise them directly and Reader/Writer call them.

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include <google/protobuf/message.h>

#include "common/transport/drop_counters.h"
#include "common/transport/envelope.h"
#include "common/transport/topics.h"
#include "common/transport/wire_version.h"

namespace hvss::transport {

// Serialises msg into out (replacing its contents, reusing its capacity) and stamps kWireVersion.
// The stamp is appended as a second encoding of field 1: protobuf parsers keep the last value of
// a singular scalar field, so the receiver sees kWireVersion whatever msg.version() was, and the
// caller's const message need not be copied. Returns false if protobuf cannot serialise msg.
bool encode_payload(const google::protobuf::Message& msg, std::string& out);

// Same bytes without the version stamp: for tests and tools that must send a message as is
// (including a wrong version).
bool encode_payload_unstamped(const google::protobuf::Message& msg, std::string& out);

// True when every double and float field, at any depth and in repeated fields, is finite.
bool all_finite(const google::protobuf::Message& msg);

// Per-kind structural checks against the envelope header (key = seat or object id, sizes of
// packed arrays, ranges). Version and finiteness are checked by check_message().
std::optional<DropReason> check_structure(const hvss::v1::ToolCommand& m, const EnvelopeHeader& h);
std::optional<DropReason> check_structure(const hvss::v1::Feedback& m, const EnvelopeHeader& h);
std::optional<DropReason> check_structure(const hvss::v1::MeshKeyframe& m, const EnvelopeHeader& h);
std::optional<DropReason> check_structure(const hvss::v1::MeshDelta& m, const EnvelopeHeader& h);
std::optional<DropReason> check_structure(const hvss::v1::SessionStatus& m,
                                          const EnvelopeHeader& h);

// Version, finiteness, structure of an already parsed message; nullopt = acceptable.
template <WireMessage Msg>
std::optional<DropReason> check_message(const Msg& msg, const EnvelopeHeader& h) {
  if (msg.version() != kWireVersion) return DropReason::kWrongVersion;
  if (!all_finite(msg)) return DropReason::kNonFinite;
  return check_structure(msg, h);
}

// The whole receive path for one sample: kind, size cap, parse, version, finiteness, structure.
// On nullopt `out` holds the message; otherwise the reason it must be dropped (out is then
// unspecified and must not be used).
template <WireMessage Msg>
std::optional<DropReason> decode_payload(const EnvelopeHeader& h,
                                         std::span<const std::byte> payload, Msg& out) {
  constexpr Kind kind = MessageKind<Msg>::value;
  if (h.kind != static_cast<uint32_t>(kind)) return DropReason::kWrongKind;
  if (payload.size() > kind_info(kind).max_payload_bytes) return DropReason::kOversized;
  if (!out.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return DropReason::kMalformed;
  }
  return check_message(out, h);
}

}  // namespace hvss::transport
