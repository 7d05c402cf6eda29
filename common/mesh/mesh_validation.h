#pragma once
// Checks a parsed mesh and repairs what can be repaired without guessing: inverted tetrahedra
// are reoriented, unreferenced points dropped. Everything else is a MeshError.

#include "common/mesh/mesh_loader.h"
#include "common/mesh/tet_mesh.h"

#include <string_view>

namespace hvss::mesh {

// A tetrahedron is degenerate when |volume| <= kDegenerateVolumeRatio * (longest edge)^3. A
// regular tetrahedron has ratio 0.118; float32 files round flat tets to about 1e-7, so this
// catches them while a sliver that is merely poor (ratio 1e-4) still loads.
inline constexpr double kDegenerateVolumeRatio = 1e-6;

// Errors: index out of range, NaN/Inf coordinate, degenerate tetrahedron, no tetrahedra.
// Repairs: inverted tets get nodes 2 and 3 swapped; points no tet uses are dropped and all
// indices remapped (given triangles touching a dropped point are removed). The report's
// format and dropped_non_tet_elements are left empty for the caller to fill.
LoadReport validate_and_repair(TetMesh& mesh, std::string_view source_name);

}  // namespace hvss::mesh
