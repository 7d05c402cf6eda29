// libFuzzer target: a TetGen .node/.ele pair from bytes. TetGen is the one format that is two
// files, so load_mesh() reads both and then validates like every other format; this target does
// the same from memory: read_tetgen() + validate_and_repair() (what mesh_loader.cc's finish()
// runs) + boundary extraction. The input is the .node text, a NUL byte, then the .ele text
// (no NUL: everything is the .node file and the .ele file is empty).
//
// The documented failure is MeshError; anything else is a finding.

#include "common/mesh/boundary_surface.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_validation.h"
#include "common/mesh/tetgen_reader.h"
#include "tests/fuzz/fuzz_check.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string_view node = input.substr(0, split);
  const std::string_view ele =
      split == std::string_view::npos ? std::string_view{} : input.substr(split + 1);
  try {
    auto loaded = hvss::mesh::read_tetgen(node, "fuzz.node", ele, "fuzz.ele");
    (void)hvss::mesh::validate_and_repair(loaded.mesh, "fuzz.node");
    const auto& mesh = loaded.mesh;
    HVSS_FUZZ_CHECK(!mesh.tets.empty());
    for (const auto& t : mesh.tets) {
      for (const auto i : t) HVSS_FUZZ_CHECK(i >= 0 && static_cast<size_t>(i) < mesh.points.size());
    }
    (void)hvss::mesh::surface_nodes(hvss::mesh::extract_boundary(mesh));
  } catch (const hvss::mesh::MeshError&) {
  }
  return 0;
}
