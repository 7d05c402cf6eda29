#pragma once
// The tissue surfaces as the collision world knows them, in the tissue model's global node
// numbering: a contact's (surface, triangle) names three model nodes through this table.

#include "common/mesh/tet_mesh.h"

#include <string>
#include <vector>

namespace hvss::scene {

struct TissueSurface {
  std::string object;                     // scene object it bounds
  int body = 0;                           // body index in the tissue model
  std::vector<mesh::Triangle> triangles;  // outward, global node indices
  bool tool_contact = true;  // the tool can touch it (scene tool.touches); else never tested
};

// Indexed by the collision world's surface id.
using SurfaceTable = std::vector<TissueSurface>;

// The ids of the surfaces a tool can touch (tool_contact), ascending.
inline std::vector<int> tool_surfaces(const SurfaceTable& table) {
  std::vector<int> out;
  for (int s = 0; s < static_cast<int>(table.size()); ++s) {
    if (table[static_cast<std::size_t>(s)].tool_contact) out.push_back(s);
  }
  return out;
}

}  // namespace hvss::scene
