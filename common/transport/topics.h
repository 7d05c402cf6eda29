#pragma once
// One DDS topic per message kind; all carry the hvss::Envelope type. The table below is the single
// place that fixes a kind's topic name, QoS and payload cap, so writers and readers always match.
//
//   kind           topic                 reliability  durability       history       cap
//   ToolCommand    hvss_ToolCommand      best effort  volatile         keep-last 1   512 B   (*)
//   Feedback       hvss_Feedback         best effort  volatile         keep-last 1   2 KiB
//   MeshKeyframe   hvss_MeshKeyframe     reliable     transient-local  keep-last 1   16 MiB
//   MeshDelta      hvss_MeshDelta        reliable     volatile         keep-last 16  4 MiB
//   SessionStatus  hvss_SessionStatus    reliable     transient-local  keep-last 1   64 KiB
//
// Histories are per instance (the envelope key: seat, or object id for meshes). Pose and feedback
// are superseded by the next sample, so a lost one must not be resent late. Deltas must arrive,
// but a reader that falls more than 16 behind on one object resynchronises from the next keyframe
// rather than stall the server. Keyframes and status are state: transient-local with keep-last 1
// gives a late joiner the latest one per instance.
//
// (*) A seat is driven by one client at a time: ToolCommand has EXCLUSIVE ownership —
// per seat, readers take only the samples of the live writer with the highest ownership strength
// (an instructor's client writes with a higher strength than the trainee's and so takes the seat
// over; when it stops, the seat falls back to the trainee). Its liveliness is MANUAL_BY_TOPIC
// with a lease of kCommandLeaseMs: every command asserts it, so a client that stops writing
// (killed, hung, unplugged) loses its seat's ownership within the lease, and the server withdraws
// a tool whose newest command is older than that (server/session/seat_table.h).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hvss/v1/wire.pb.h"

namespace hvss::transport {

enum class Kind : uint32_t {
  kToolCommand = 1,
  kFeedback = 2,
  kMeshKeyframe = 3,
  kMeshDelta = 4,
  kSessionStatus = 5,
};
inline constexpr std::size_t kKindCount = 5;

struct TopicQos {
  bool reliable = false;
  bool transient_local = false;
  int32_t history_depth = 1;  // keep-last depth per instance
  bool exclusive_ownership = false;
  int32_t liveliness_lease_ms = 0;  // > 0: MANUAL_BY_TOPIC with this lease; 0: automatic, infinite
};

// The ToolCommand liveliness lease (see (*) above): a client writes at 1 kHz, so 250 ms is 250
// missed commands — no false alarm from scheduling jitter — and a seat whose client vanished is
// handed back or withdrawn within half a second.
inline constexpr int32_t kCommandLeaseMs = 250;

struct KindInfo {
  Kind kind;
  std::string_view name;   // message name, for logs
  std::string_view topic;  // DDS topic name
  TopicQos qos;
  std::size_t max_payload_bytes;  // larger payloads are refused by writers, dropped by readers
};

// Throws std::invalid_argument for a value outside Kind.
const KindInfo& kind_info(Kind kind);
// Index 0..kKindCount-1 of a kind (for per-kind tables).
std::size_t kind_index(Kind kind);

// Maps a wire message type to its kind: MessageKind<hvss::v1::Feedback>::value == Kind::kFeedback.
template <class Msg>
struct MessageKind;
template <>
struct MessageKind<hvss::v1::ToolCommand> {
  static constexpr Kind value = Kind::kToolCommand;
};
template <>
struct MessageKind<hvss::v1::Feedback> {
  static constexpr Kind value = Kind::kFeedback;
};
template <>
struct MessageKind<hvss::v1::MeshKeyframe> {
  static constexpr Kind value = Kind::kMeshKeyframe;
};
template <>
struct MessageKind<hvss::v1::MeshDelta> {
  static constexpr Kind value = Kind::kMeshDelta;
};
template <>
struct MessageKind<hvss::v1::SessionStatus> {
  static constexpr Kind value = Kind::kSessionStatus;
};

template <class Msg>
concept WireMessage = requires {
  MessageKind<Msg>::value;
};

}  // namespace hvss::transport
