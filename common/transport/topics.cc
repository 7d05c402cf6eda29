#include "common/transport/topics.h"

#include <array>
#include <stdexcept>
#include <string>

namespace hvss::transport {
namespace {

// Caps: a ToolCommand is ~90 bytes and a Feedback ~250, so their caps only leave room for growth.
// A float keyframe costs 12 bytes per vertex: 16 MiB is ~1.4 M vertices. Deltas use zigzag
// varints, at most 4 + 3 * 5 bytes per vertex.
constexpr std::array<KindInfo, kKindCount> kKinds{{
    {Kind::kToolCommand,
     "ToolCommand",
     "hvss_ToolCommand",
     {false, false, 1, true, kCommandLeaseMs},
     512},
    {Kind::kFeedback, "Feedback", "hvss_Feedback", {false, false, 1}, 2048},
    {Kind::kMeshKeyframe, "MeshKeyframe", "hvss_MeshKeyframe", {true, true, 1}, 16u << 20},
    {Kind::kMeshDelta, "MeshDelta", "hvss_MeshDelta", {true, false, 16}, 4u << 20},
    {Kind::kSessionStatus, "SessionStatus", "hvss_SessionStatus", {true, true, 1}, 64u << 10},
}};

}  // namespace

std::size_t kind_index(Kind kind) {
  const auto v = static_cast<uint32_t>(kind);
  if (v < 1 || v > kKindCount) {
    throw std::invalid_argument("hvss transport: unknown message kind " + std::to_string(v));
  }
  return v - 1;
}

const KindInfo& kind_info(Kind kind) { return kKinds[kind_index(kind)]; }

}  // namespace hvss::transport
