#pragma once
// Entry point of mesh loading: read a file (or a buffer), recognise its format from the content,
// parse it and validate/repair the result. Every failure is a MeshError naming file and reason.

#include "common/mesh/tet_mesh.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hvss::mesh {

// What loading did to the file's content, so callers can log or reject repaired meshes.
struct LoadReport {
  std::string format;  // "msh1", "msh2", "msh41", "vtk", "vtu", "tetgen"
  int reoriented_tets = 0;
  int dropped_points = 0;
  int dropped_non_tet_elements = 0;  // lines, quads, hexahedra...; triangles are kept
  std::vector<std::string> warnings;
};

struct LoadedMesh {
  TetMesh mesh;
  LoadReport report;
};

// Reads, parses and validates a mesh file. TetGen is the one format recognised by name: given
// x.node or x.ele, the sibling file is read too. Throws MeshError.
LoadedMesh load_mesh(const std::filesystem::path& file);

// Same from memory; source_name only appears in messages. Throws MeshError.
LoadedMesh parse_mesh(std::string_view content, std::string_view source_name);

}  // namespace hvss::mesh
