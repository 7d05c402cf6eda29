#include "client/network/mesh_json.h"

namespace hvss::client {
namespace {

nlohmann::json counts_json(const std::array<uint64_t, kMeshResultCount>& counts) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t r = 1; r < counts.size(); ++r) {
    j[to_string(static_cast<MeshResult>(r))] = counts[r];
  }
  return j;
}

// One entry per object: its identity and state, plus `key` = what `value` gives.
template <class Value>
nlohmann::json objects_json(const MeshSubscriberSnapshot& m, const char* key, Value value) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : m.meshes) {
    objects.push_back({{"id", o.object_id},
                       {"name", o.object},
                       {"step", o.step},
                       {"in_sync", o.in_sync},
                       {key, value(o)}});
  }
  return objects;
}

}  // namespace

nlohmann::json mesh_stats_json(const MeshSubscriberSnapshot& m, bool at_final_step) {
  return {{"keyframes_applied", m.stats.keyframes_applied},
          {"deltas_applied", m.stats.deltas_applied},
          {"resyncs", m.stats.resyncs},
          {"keyframes_rejected", counts_json(m.stats.keyframes_rejected)},
          {"deltas_rejected", counts_json(m.stats.deltas_rejected)},
          {"transport_dropped",
           {{"MeshKeyframe", m.keyframe_drops.total()}, {"MeshDelta", m.delta_drops.total()}}},
          {"server_step", m.server_step},
          {"payload_bytes", m.payload_bytes},
          {"at_final_step", at_final_step},
          {"objects",
           objects_json(m, "vertices", [](const ReceivedMesh& o) { return o.vertex_count; })}};
}

nlohmann::json mesh_positions_json(const MeshSubscriberSnapshot& m, bool at_final_step) {
  return {{"at_final_step", at_final_step},
          {"server_step", m.server_step},
          {"objects",
           objects_json(
               m, "positions", [](const ReceivedMesh& o) -> const auto& { return o.positions; })}};
}

}  // namespace hvss::client
