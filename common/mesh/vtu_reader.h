#pragma once
// VTK XML UnstructuredGrid reader (.vtu; also SOFA's Bunny.vtk, which is XML despite its name).
// DataArrays may be ASCII or inline base64 "binary" without compression (UInt32/UInt64 size
// header, either byte order). Appended and compressed data are rejected with a clear MeshError.
// Keeps tetrahedra (10) and triangles (5); drops other cells. The result is not validated yet.
// The XML is parsed by pugixml; errors name the file and line of the element at fault.

#include "common/mesh/mesh_loader.h"

#include <string_view>

namespace hvss::mesh {

// content must be XML with a <VTKFile> root. Throws MeshError.
LoadedMesh read_vtu(std::string_view content, std::string_view source_name);

}  // namespace hvss::mesh
