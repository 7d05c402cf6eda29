// libFuzzer target: a mesh file from bytes, through what the programs do with every mesh file
// (server/scene/scene_meshes.cc): content dispatch (Gmsh 1/2.2/4.1, legacy VTK, VTU), parse,
// validate and repair (mesh_loader.h), then boundary extraction. The documented failure is
// MeshError; any other exception escapes and is a finding, as are crashes, leaks and UB.
//
// On top of "no crash", a mesh that loads must be what validation promises (indices in range,
// finite points, positive volumes) and must survive a round trip through the Gmsh 4.1 writer
// unchanged: the writer exists so tools can export what the loader accepted.

#include "common/mesh/boundary_surface.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_loader.h"
#include "common/mesh/mesh_writer.h"
#include "tests/fuzz/fuzz_check.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace {

using hvss::mesh::Index;
using hvss::mesh::TetMesh;

void check_valid(const TetMesh& m) {
  HVSS_FUZZ_CHECK(!m.tets.empty());
  const auto n = static_cast<Index>(m.points.size());
  for (const auto& p : m.points) HVSS_FUZZ_CHECK(p.allFinite());
  for (const auto& t : m.tets) {
    for (const Index i : t) HVSS_FUZZ_CHECK(i >= 0 && i < n);
    HVSS_FUZZ_CHECK(hvss::mesh::signed_volume(m.points[t[0]], m.points[t[1]], m.points[t[2]],
                                              m.points[t[3]]) > 0);
  }
  for (const auto& tri : m.given_triangles) {
    for (const Index i : tri) HVSS_FUZZ_CHECK(i >= 0 && i < n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  hvss::mesh::LoadedMesh loaded;
  try {
    // Not named .node/.ele: those are the TetGen pair, fuzzed by fuzz_tetgen.
    loaded = hvss::mesh::parse_mesh(content, "fuzz-input");
  } catch (const hvss::mesh::MeshError&) {
    return 0;
  }
  const TetMesh& mesh = loaded.mesh;
  check_valid(mesh);

  const auto surface = hvss::mesh::extract_boundary(mesh);
  for (const auto& tri : surface.triangles) {
    for (const Index i : tri)
      HVSS_FUZZ_CHECK(i >= 0 && static_cast<size_t>(i) < mesh.points.size());
  }
  (void)hvss::mesh::surface_nodes(surface);

  // Round trip: the validated mesh is already oriented and compact, so it must come back as is.
  hvss::mesh::LoadedMesh again;
  try {
    again = hvss::mesh::parse_mesh(hvss::mesh::format_msh41(mesh), "fuzz-roundtrip.msh");
  } catch (const hvss::mesh::MeshError&) {
    HVSS_FUZZ_CHECK(!"a loaded mesh must load again after format_msh41");
  }
  HVSS_FUZZ_CHECK(again.mesh.points == mesh.points);
  HVSS_FUZZ_CHECK(again.mesh.tets == mesh.tets);
  HVSS_FUZZ_CHECK(again.mesh.given_triangles == mesh.given_triangles);
  HVSS_FUZZ_CHECK(again.report.reoriented_tets == 0 && again.report.dropped_points == 0);
  return 0;
}
