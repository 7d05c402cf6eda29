#pragma once
// JSON views of a MeshSubscriber's state, shared by hvss-client (--mesh, --mesh-out) and
// hvss-observe (--summary-json, --mesh-out), so both report the same fields and tests read one
// format.

#include "client/network/mesh_receiver.h"

#include <nlohmann/json.hpp>

namespace hvss::client {

// Receiver counts: applied, rejected by reason, transport drops, server step, per-object state.
nlohmann::json mesh_stats_json(const MeshSubscriberSnapshot& m, bool at_final_step);

// The reconstruction itself: {at_final_step, server_step, objects: [{id, name, step, in_sync,
// positions}]}, comparable with hvss-server --final-mesh.
nlohmann::json mesh_positions_json(const MeshSubscriberSnapshot& m, bool at_final_step);

}  // namespace hvss::client
