#pragma once
// Input format of fuzz_wire, shared with the seed generator (make_wire_seeds.cc): a sequence of
// received DDS samples, each
//
//   u8 topic   which reader takes the sample: topic % 5 -> ToolCommand, Feedback, MeshKeyframe,
//              MeshDelta, SessionStatus (the order of transport::Kind)
//   u8 kind    the envelope's kind field as sent (== the topic's kind for a well-formed sample;
//              anything else must be dropped as kWrongKind)
//   u8 seat    the envelope's key (seat or object id)
//   u16 len    little-endian payload length; a last record may be shorter (truncated)
//   len bytes  the protobuf payload
//
// A stream rather than one message so the stateful receiver (client/network/mesh_receiver.h)
// sees keyframes followed by chains of deltas, duplicates and gaps.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace hvss::fuzz {

inline constexpr std::size_t kWireTopics = 5;
inline constexpr std::size_t kWireRecordHeader = 5;

struct WireRecord {
  std::uint8_t topic = 0;
  std::uint8_t kind = 0;
  std::uint8_t seat = 0;
  std::span<const std::byte> payload;
};

// Splits the next record off `in`; false when `in` has no complete header left.
inline bool next_record(std::span<const std::byte>& in, WireRecord& out) {
  if (in.size() < kWireRecordHeader) return false;
  out.topic = static_cast<std::uint8_t>(in[0]);
  out.kind = static_cast<std::uint8_t>(in[1]);
  out.seat = static_cast<std::uint8_t>(in[2]);
  std::size_t len = static_cast<std::size_t>(in[3]) | (static_cast<std::size_t>(in[4]) << 8);
  in = in.subspan(kWireRecordHeader);
  if (len > in.size()) len = in.size();
  out.payload = in.first(len);
  in = in.subspan(len);
  return true;
}

// Appends one record; the payload must be shorter than 64 KiB.
inline void append_record(std::string& out, std::uint8_t topic, std::uint8_t kind,
                          std::uint8_t seat, std::string_view payload) {
  out.push_back(static_cast<char>(topic));
  out.push_back(static_cast<char>(kind));
  out.push_back(static_cast<char>(seat));
  out.push_back(static_cast<char>(payload.size() & 0xff));
  out.push_back(static_cast<char>((payload.size() >> 8) & 0xff));
  out.append(payload);
}

}  // namespace hvss::fuzz
