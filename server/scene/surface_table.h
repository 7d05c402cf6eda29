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
};

// Indexed by the collision world's surface id.
using SurfaceTable = std::vector<TissueSurface>;

}  // namespace hvss::scene
