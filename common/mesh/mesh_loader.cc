#include "common/mesh/mesh_loader.h"

#include "common/mesh/gmsh_reader.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_validation.h"
#include "common/mesh/tetgen_reader.h"
#include "common/mesh/vtk_legacy_reader.h"
#include "common/mesh/vtu_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

namespace hvss::mesh {
namespace {

std::string read_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw MeshError(file.string() + ": is a directory, not a mesh file");
  }
  std::ifstream is(file, std::ios::binary);
  if (!is) throw MeshError(file.string() + ": cannot open file (" + std::strerror(errno) + ")");
  std::string content((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  if (is.bad()) throw MeshError(file.string() + ": read error");
  return content;
}

std::string_view strip_leading(std::string_view s) {
  if (s.substr(0, 3) == "\xEF\xBB\xBF") s.remove_prefix(3);  // UTF-8 byte-order mark
  const auto p = s.find_first_not_of(" \t\r\n");
  return p == std::string_view::npos ? std::string_view{} : s.substr(p);
}

// Validation and the reader's own counts end up in one report.
LoadedMesh finish(LoadedMesh loaded, std::string_view source_name) {
  LoadReport checked = validate_and_repair(loaded.mesh, source_name);
  LoadReport& report = loaded.report;
  report.reoriented_tets = checked.reoriented_tets;
  report.dropped_points = checked.dropped_points;
  if (report.dropped_non_tet_elements > 0) {
    report.warnings.push_back("dropped " + std::to_string(report.dropped_non_tet_elements) +
                              " elements that are neither tetrahedra nor triangles");
  }
  report.warnings.insert(report.warnings.end(), checked.warnings.begin(), checked.warnings.end());
  return loaded;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

LoadedMesh parse_mesh(std::string_view content, std::string_view source_name) {
  const std::string_view head = strip_leading(content);
  if (head.empty()) throw MeshError(std::string(source_name) + ": empty file");
  // The content decides, not the name: SOFA's Bunny.vtk is VTK XML.
  if (head.starts_with("$MeshFormat") || head.starts_with("$NOD")) {
    return finish(read_gmsh(content, source_name), source_name);
  }
  if (head.starts_with("# vtk DataFile")) {
    return finish(read_vtk_legacy(content, source_name), source_name);
  }
  if (head.front() == '<' && content.find("<VTKFile") != std::string_view::npos) {
    return finish(read_vtu(content, source_name), source_name);
  }
  if (ends_with(source_name, ".node") || ends_with(source_name, ".ele")) {
    throw MeshError(std::string(source_name) +
                    ": TetGen meshes need both the .node and the .ele file; use load_mesh()");
  }
  std::string start(head.substr(0, std::min(head.find_first_of("\r\n"), std::size_t{24})));
  for (char& c : start) {
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  }
  throw MeshError(std::string(source_name) +
                  ": unknown mesh format (expected Gmsh .msh, legacy VTK, VTK XML or TetGen), "
                  "file starts with '" +
                  start + "'");
}

LoadedMesh load_mesh(const std::filesystem::path& file) {
  if (is_tetgen_path(file)) {
    const auto [node, ele] = tetgen_pair(file);
    std::error_code ec;
    for (const auto& part : {node, ele}) {
      if (!std::filesystem::exists(part, ec)) {
        throw MeshError(file.string() + ": TetGen mesh needs " + part.string() +
                        ", which does not exist");
      }
    }
    const std::string node_text = read_file(node);
    const std::string ele_text = read_file(ele);
    const std::string node_name = node.string();
    return finish(read_tetgen(node_text, node_name, ele_text, ele.string()), node_name);
  }
  const std::string content = read_file(file);
  return parse_mesh(content, file.string());
}

}  // namespace hvss::mesh
