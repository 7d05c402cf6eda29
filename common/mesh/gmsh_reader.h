#pragma once
// Gmsh .msh ASCII reader: format 1 ($NOD/$ELM), 2.x ($Nodes/$Elements) and 4.1 (entity blocks).
// Keeps tetrahedra (type 4) and triangles (type 2); counts every other element as dropped.
// The result is not validated yet (mesh_loader does that).

#include "common/mesh/mesh_loader.h"

#include <string_view>

namespace hvss::mesh {

// content must start (after whitespace) with $NOD or $MeshFormat. Throws MeshError.
LoadedMesh read_gmsh(std::string_view content, std::string_view source_name);

}  // namespace hvss::mesh
