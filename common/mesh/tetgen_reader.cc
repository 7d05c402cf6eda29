#include "common/mesh/tetgen_reader.h"

#include "common/mesh/node_tag_map.h"
#include "common/mesh/text_cursor.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace hvss::mesh {
namespace {

using detail::capped_reserve;
using detail::NodeTagMap;
using detail::TextCursor;

std::string str(std::int64_t v) { return std::to_string(v); }

void read_nodes(TextCursor& cur, NodeTagMap& nodes, TetMesh& mesh) {
  const std::int64_t n = cur.count("number of points");
  const std::int64_t dim = cur.integer("dimension");
  if (dim != 3) cur.fail("dimension " + str(dim) + " is not supported (need 3)");
  cur.skip_line();  // attribute and boundary-marker counts: trailing values are skipped per line
  const std::size_t cap = capped_reserve(n, cur.remaining_bytes(), 8);
  mesh.points.reserve(cap);
  nodes.reserve(cap);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t tag = cur.integer("point number");
    nodes.add(tag, cur.line());
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      p[k] = cur.real("point coordinate");
      if (!std::isfinite(p[k])) cur.fail("point " + str(tag) + ": NaN/Inf coordinate");
    }
    mesh.points.push_back(p);
    cur.skip_line();
  }
  if (!cur.at_end()) {
    (void)cur.next();
    cur.fail("more points than the declared " + str(n) + " (wrong counts)");
  }
  nodes.build(cur);
}

void read_elements(TextCursor& cur, const NodeTagMap& nodes, TetMesh& mesh) {
  const std::int64_t n = cur.count("number of tetrahedra");
  const std::int64_t per_tet = cur.integer("nodes per tetrahedron");
  if (per_tet != 4 && per_tet != 10) {
    cur.fail(str(per_tet) + " nodes per tetrahedron is not supported (need 4 or 10)");
  }
  cur.skip_line();
  mesh.tets.reserve(capped_reserve(n, cur.remaining_bytes(), 10));
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t tag = cur.integer("tetrahedron number");
    Tet tet{};
    // The first four of a 10-node tetrahedron are its corners; the rest are skipped as extras.
    for (auto& index : tet) {
      const std::int64_t node = cur.integer("tetrahedron node");
      const auto found = nodes.find(node);
      if (!found) {
        cur.fail("tetrahedron " + str(tag) + ": point " + str(node) +
                 " is not in the .node file (index out of range)");
      }
      index = *found;
    }
    mesh.tets.push_back(tet);
    cur.skip_line();
  }
  if (!cur.at_end()) {
    (void)cur.next();
    cur.fail("more tetrahedra than the declared " + str(n) + " (wrong counts)");
  }
}

}  // namespace

LoadedMesh read_tetgen(std::string_view node_content, std::string_view node_name,
                       std::string_view ele_content, std::string_view ele_name) {
  LoadedMesh out;
  out.report.format = "tetgen";
  NodeTagMap nodes;
  TextCursor node_cur(node_content, node_name, 1, '#');
  read_nodes(node_cur, nodes, out.mesh);
  TextCursor ele_cur(ele_content, ele_name, 1, '#');
  read_elements(ele_cur, nodes, out.mesh);
  return out;
}

bool is_tetgen_path(const std::filesystem::path& file) {
  const auto ext = file.extension();
  return ext == ".node" || ext == ".ele";
}

std::pair<std::filesystem::path, std::filesystem::path> tetgen_pair(
    const std::filesystem::path& file) {
  auto node = file;
  auto ele = file;
  node.replace_extension(".node");
  ele.replace_extension(".ele");
  return {node, ele};
}

}  // namespace hvss::mesh
