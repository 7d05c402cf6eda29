#include "common/mesh/gmsh_reader.h"

#include "common/mesh/node_tag_map.h"
#include "common/mesh/text_cursor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hvss::mesh {
namespace {

using detail::capped_reserve;
using detail::NodeTagMap;
using detail::TextCursor;

constexpr std::int64_t kGmshTriangle = 2;
constexpr std::int64_t kGmshTetrahedron = 4;

std::string str(std::int64_t v) { return std::to_string(v); }

bool is_section_marker(std::string_view token) { return !token.empty() && token.front() == '$'; }

// Fails with a "wrong count" message when a section ends before the count its header declared;
// without this the $End marker would be reported as a bad number.
void expect_more(TextCursor& cur, std::int64_t declared, std::int64_t found, const char* what) {
  if (is_section_marker(cur.peek())) {
    (void)cur.next();
    cur.fail("section declares " + str(declared) + " " + what + " but ends after " + str(found));
  }
}

void expect_end(TextCursor& cur, std::string_view end_marker, std::int64_t declared,
                const char* what) {
  if (cur.at_end()) cur.expect(end_marker);  // reports the truncation
  const std::string_view token = cur.next();
  if (token == end_marker) return;
  cur.fail("more " + std::string(what) + " than the declared " + str(declared) + " (expected " +
           std::string(end_marker) + ", found '" + std::string(token.substr(0, 40)) + "')");
}

Eigen::Vector3d read_point(TextCursor& cur, std::int64_t tag) {
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    p[k] = cur.real("node coordinate");
    if (!std::isfinite(p[k])) cur.fail("node " + str(tag) + ": NaN/Inf coordinate");
  }
  return p;
}

void expect_line_end(TextCursor& cur, std::string_view what, std::int64_t tag) {
  if (!cur.at_line_end()) {
    const std::string_view extra = cur.next();
    cur.fail(std::string(what) + " " + str(tag) + ": unexpected extra value '" +
             std::string(extra.substr(0, 40)) + "' (wrong count?)");
  }
}

// Reads the skipped-to end of a section the reader does not need ($PhysicalNames, $NodeData...).
void skip_section(TextCursor& cur, std::string_view name) {
  const std::string end = "$End" + std::string(name.substr(1));
  const int start_line = cur.line();
  for (;;) {
    const std::string_view token = cur.next();
    if (token.empty()) {
      cur.fail_at(start_line, "section " + std::string(name) + " is not closed by " + end +
                                  " (truncated file?)");
    }
    if (token == end) return;
  }
}

// Turns element records into tets/triangles; shared by all three versions.
class ElementCollector {
 public:
  ElementCollector(TextCursor& cur, const NodeTagMap& nodes, LoadedMesh& out)
      : cur_(cur), nodes_(nodes), out_(out) {}

  void reserve(std::size_t n) {
    out_.mesh.tets.reserve(n);
    tags_.reserve(n);
  }

  // The node list follows on the same line; its length is implied by the type (2.x, 4.1).
  void add(std::int64_t tag, std::int64_t type) {
    tags_.emplace_back(tag, cur_.line());
    if (type == kGmshTetrahedron) {
      out_.mesh.tets.push_back(read_nodes<4>(tag));
      expect_line_end(cur_, "element", tag);
    } else if (type == kGmshTriangle) {
      out_.mesh.given_triangles.push_back(read_nodes<3>(tag));
      expect_line_end(cur_, "element", tag);
    } else {
      // Elements are one per line in every ASCII version, so no table of node counts per type.
      ++out_.report.dropped_non_tet_elements;
      cur_.skip_line();
    }
  }

  // Format 1 states the node count explicitly.
  void add_counted(std::int64_t tag, std::int64_t type, std::int64_t node_count) {
    const std::int64_t expected = type == kGmshTetrahedron ? 4 : type == kGmshTriangle ? 3 : -1;
    if (expected > 0 && node_count != expected) {
      cur_.fail("element " + str(tag) + ": type " + str(type) + " needs " + str(expected) +
                " nodes, the record says " + str(node_count));
    }
    if (expected > 0) {
      add(tag, type);
      return;
    }
    tags_.emplace_back(tag, cur_.line());
    ++out_.report.dropped_non_tet_elements;
    for (std::int64_t k = 0; k < node_count; ++k) (void)cur_.integer("element node tag");
  }

  // Element tags identify elements; a repeated one means a corrupt or hand-broken file.
  void check_unique_tags() {
    std::sort(tags_.begin(), tags_.end());
    for (std::size_t i = 1; i < tags_.size(); ++i) {
      if (tags_[i].first == tags_[i - 1].first) {
        const auto [first, second] = std::minmax(tags_[i].second, tags_[i - 1].second);
        cur_.fail_at(second, "element tag " + str(tags_[i].first) +
                                 " is used more than once (also at line " + str(first) + ")");
      }
    }
  }

 private:
  template <std::size_t N>
  std::array<Index, N> read_nodes(std::int64_t tag) {
    std::array<Index, N> result{};
    for (auto& index : result) {
      const std::int64_t node = cur_.integer("element node tag");
      const auto found = nodes_.find(node);
      if (!found) {
        cur_.fail("element " + str(tag) + ": node " + str(node) +
                  " is not defined (index out of range)");
      }
      index = *found;
    }
    return result;
  }

  TextCursor& cur_;
  const NodeTagMap& nodes_;
  LoadedMesh& out_;
  std::vector<std::pair<std::int64_t, int>> tags_;
};

// Format 1 and 2.x node records: "tag x y z", one per line.
void read_simple_nodes(TextCursor& cur, NodeTagMap& nodes, TetMesh& mesh,
                       std::string_view end_marker) {
  const std::int64_t n = cur.count("number of nodes");
  const std::size_t cap = capped_reserve(n, cur.remaining_bytes(), 8);
  mesh.points.reserve(cap);
  nodes.reserve(cap);
  for (std::int64_t i = 0; i < n; ++i) {
    expect_more(cur, n, i, "nodes");
    const std::int64_t tag = cur.integer("node tag");
    nodes.add(tag, cur.line());
    mesh.points.push_back(read_point(cur, tag));
    expect_line_end(cur, "node", tag);
  }
  expect_end(cur, end_marker, n, "nodes");
  nodes.build(cur);
}

void read_v1(TextCursor& cur, LoadedMesh& out) {
  NodeTagMap nodes;
  ElementCollector elements(cur, nodes, out);
  bool have_nodes = false;
  bool have_elements = false;
  while (!cur.at_end()) {
    const std::string_view token = cur.next();
    if (token == "$NOD") {
      if (have_nodes) cur.fail("second $NOD section is not supported");
      read_simple_nodes(cur, nodes, out.mesh, "$ENDNOD");
      have_nodes = true;
    } else if (token == "$ELM") {
      if (!have_nodes) cur.fail("$ELM section before $NOD");
      if (have_elements) cur.fail("second $ELM section is not supported");
      const std::int64_t n = cur.count("number of elements");
      elements.reserve(capped_reserve(n, cur.remaining_bytes(), 18));
      for (std::int64_t i = 0; i < n; ++i) {
        expect_more(cur, n, i, "elements");
        const std::int64_t tag = cur.integer("element tag");
        const std::int64_t type = cur.integer("element type");
        (void)cur.integer("physical region");
        (void)cur.integer("elementary region");
        const std::int64_t node_count = cur.integer("number of element nodes");
        if (node_count < 0 || node_count > 1000) {
          cur.fail("element " + str(tag) + ": implausible node count " + str(node_count));
        }
        elements.add_counted(tag, type, node_count);
      }
      expect_end(cur, "$ENDELM", n, "elements");
      have_elements = true;
    } else if (is_section_marker(token)) {
      // Format 1 names its end markers $END<NAME>.
      const std::string end = "$END" + std::string(token.substr(1));
      while (cur.next() != end) {
        if (cur.at_end()) cur.fail("section " + std::string(token) + " is not closed");
      }
    } else {
      cur.fail("unexpected '" + std::string(token.substr(0, 40)) + "' outside a section");
    }
  }
  if (!have_nodes) cur.fail("no $NOD section");
  if (!have_elements) cur.fail("no $ELM section");
  elements.check_unique_tags();
}

void read_v2_elements(TextCursor& cur, ElementCollector& elements) {
  const std::int64_t n = cur.count("number of elements");
  elements.reserve(capped_reserve(n, cur.remaining_bytes(), 18));
  for (std::int64_t i = 0; i < n; ++i) {
    expect_more(cur, n, i, "elements");
    const std::int64_t tag = cur.integer("element tag");
    const std::int64_t type = cur.integer("element type");
    const std::int64_t tag_count = cur.integer("number of element tags");
    if (tag_count < 0 || tag_count > 1000) {
      cur.fail("element " + str(tag) + ": implausible number of tags " + str(tag_count));
    }
    for (std::int64_t k = 0; k < tag_count; ++k) (void)cur.integer("element tag value");
    elements.add(tag, type);
  }
  expect_end(cur, "$EndElements", n, "elements");
}

void read_v41_nodes(TextCursor& cur, NodeTagMap& nodes, TetMesh& mesh) {
  const std::int64_t blocks = cur.count("number of node blocks");
  const std::int64_t n = cur.count("number of nodes");
  (void)cur.integer("minimum node tag");
  (void)cur.integer("maximum node tag");
  const std::size_t cap = capped_reserve(n, cur.remaining_bytes(), 8);
  mesh.points.reserve(cap);
  nodes.reserve(cap);
  std::int64_t total = 0;
  std::vector<std::int64_t> block_tags;
  for (std::int64_t b = 0; b < blocks; ++b) {
    expect_more(cur, blocks, b, "node blocks");
    const std::int64_t dim = cur.integer("entity dimension");
    (void)cur.integer("entity tag");
    const std::int64_t parametric = cur.integer("parametric flag");
    const std::int64_t k = cur.count("number of nodes in block");
    if (dim < 0 || dim > 3) cur.fail("node block " + str(b + 1) + ": bad entity dimension");
    if (total + k > n) {
      cur.fail("node blocks hold more nodes than the declared " + str(n) + " (wrong counts)");
    }
    // Tags come first, then the coordinates in the same order.
    block_tags.clear();
    for (std::int64_t i = 0; i < k; ++i) {
      expect_more(cur, k, i, "nodes in the block");
      block_tags.push_back(cur.integer("node tag"));
      nodes.add(block_tags.back(), cur.line());
    }
    for (std::int64_t i = 0; i < k; ++i) {
      const std::int64_t tag = block_tags[static_cast<std::size_t>(i)];
      expect_more(cur, k, i, "node coordinates in the block");
      mesh.points.push_back(read_point(cur, tag));
      // Parametric nodes carry dim extra (u, v, w) values that a tet mesh does not use.
      if (parametric != 0) {
        for (std::int64_t u = 0; u < dim; ++u) (void)cur.real("parametric coordinate");
      }
      expect_line_end(cur, "node", tag);
    }
    total += k;
  }
  if (total != n) {
    cur.fail("node blocks hold " + str(total) + " nodes but the header declares " + str(n));
  }
  expect_end(cur, "$EndNodes", blocks, "node blocks");
  nodes.build(cur);
}

void read_v41_elements(TextCursor& cur, ElementCollector& elements) {
  const std::int64_t blocks = cur.count("number of element blocks");
  const std::int64_t n = cur.count("number of elements");
  (void)cur.integer("minimum element tag");
  (void)cur.integer("maximum element tag");
  elements.reserve(capped_reserve(n, cur.remaining_bytes(), 10));
  std::int64_t total = 0;
  for (std::int64_t b = 0; b < blocks; ++b) {
    expect_more(cur, blocks, b, "element blocks");
    (void)cur.integer("entity dimension");
    (void)cur.integer("entity tag");
    const std::int64_t type = cur.integer("element type");
    const std::int64_t k = cur.count("number of elements in block");
    if (total + k > n) {
      cur.fail("element blocks hold more elements than the declared " + str(n) + " (wrong counts)");
    }
    for (std::int64_t i = 0; i < k; ++i) {
      expect_more(cur, k, i, "elements in the block");
      elements.add(cur.integer("element tag"), type);
    }
    total += k;
  }
  if (total != n) {
    cur.fail("element blocks hold " + str(total) + " elements but the header declares " + str(n));
  }
  expect_end(cur, "$EndElements", blocks, "element blocks");
}

enum class Version { kV2, kV41 };

Version read_format_header(TextCursor& cur) {
  cur.expect("$MeshFormat");
  const std::string_view version = cur.next();
  const int version_line = cur.line();
  const std::int64_t file_type = cur.integer("file type");
  (void)cur.integer("data size");
  if (file_type != 0) {
    cur.fail("binary .msh files are not supported (file type " + str(file_type) +
             "); save the mesh as ASCII");
  }
  cur.expect("$EndMeshFormat");
  if (version == "2" || version == "2.0" || version == "2.1" || version == "2.2") {
    return Version::kV2;
  }
  if (version == "4.1") return Version::kV41;
  cur.fail_at(version_line, "unsupported Gmsh version '" + std::string(version.substr(0, 20)) +
                                "' (supported: 1, 2.x, 4.1)");
}

void read_v2_or_v41(TextCursor& cur, Version version, LoadedMesh& out) {
  NodeTagMap nodes;
  ElementCollector elements(cur, nodes, out);
  bool have_nodes = false;
  bool have_elements = false;
  while (!cur.at_end()) {
    const std::string_view token = cur.next();
    if (token == "$Nodes") {
      if (have_nodes) cur.fail("second $Nodes section is not supported");
      if (version == Version::kV2) {
        read_simple_nodes(cur, nodes, out.mesh, "$EndNodes");
      } else {
        read_v41_nodes(cur, nodes, out.mesh);
      }
      have_nodes = true;
    } else if (token == "$Elements") {
      if (!have_nodes) cur.fail("$Elements section before $Nodes");
      if (have_elements) cur.fail("second $Elements section is not supported");
      if (version == Version::kV2) {
        read_v2_elements(cur, elements);
      } else {
        read_v41_elements(cur, elements);
      }
      have_elements = true;
    } else if (is_section_marker(token)) {
      skip_section(cur, token);
    } else {
      cur.fail("unexpected '" + std::string(token.substr(0, 40)) + "' outside a section");
    }
  }
  if (!have_nodes) cur.fail("no $Nodes section");
  if (!have_elements) cur.fail("no $Elements section");
  elements.check_unique_tags();
}

}  // namespace

LoadedMesh read_gmsh(std::string_view content, std::string_view source_name) {
  TextCursor cur(content, source_name);
  LoadedMesh out;
  if (cur.peek() == "$NOD") {
    out.report.format = "msh1";
    read_v1(cur, out);
    return out;
  }
  const Version version = read_format_header(cur);
  out.report.format = version == Version::kV2 ? "msh2" : "msh41";
  read_v2_or_v41(cur, version, out);
  return out;
}

}  // namespace hvss::mesh
