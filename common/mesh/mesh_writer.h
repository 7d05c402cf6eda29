#pragma once
// Gmsh 4.1 ASCII writer, mainly so tests can round-trip the 4.1 reader and tools can export.

#include "common/mesh/tet_mesh.h"

#include <filesystem>
#include <string>

namespace hvss::mesh {

// One volume entity holding all nodes (tags 1..n) and tets; given triangles go in a surface
// entity. Coordinates use the shortest text that reads back bit-exact.
std::string format_msh41(const TetMesh& mesh);

// Writes format_msh41(mesh) to file. Throws MeshError when the file cannot be written.
void write_msh41(const TetMesh& mesh, const std::filesystem::path& file);

}  // namespace hvss::mesh
