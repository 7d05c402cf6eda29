#pragma once
// Legacy VTK reader: ASCII DATASET UNSTRUCTURED_GRID with POINTS, CELLS (classic "n i0 i1 ..."
// records or the 5.1 OFFSETS/CONNECTIVITY layout) and CELL_TYPES. Keeps tetrahedra (10) and
// triangles (5); drops other cells. The result is not validated yet.

#include "common/mesh/mesh_loader.h"

#include <string_view>

namespace hvss::mesh {

// content must start with "# vtk DataFile". Throws MeshError.
LoadedMesh read_vtk_legacy(std::string_view content, std::string_view source_name);

}  // namespace hvss::mesh
