#include "common/mesh/vtk_legacy_reader.h"

#include "common/mesh/text_cursor.h"
#include "common/mesh/vtk_cell_types.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace hvss::mesh {
namespace {

using detail::capped_reserve;
using detail::TextCursor;

std::string str(std::int64_t v) { return std::to_string(v); }

// Cells as offsets into one connectivity list, whichever layout the file used.
struct Cells {
  std::vector<std::int64_t> offsets{0};
  std::vector<std::int64_t> connectivity;
  int line = 0;
};

void read_points(TextCursor& cur, TetMesh& mesh) {
  const std::int64_t n = cur.count("number of points");
  (void)cur.next();  // data type (float, double...): ASCII numbers parse the same way
  mesh.points.reserve(capped_reserve(n, cur.remaining_bytes(), 6));
  for (std::int64_t i = 0; i < n; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      p[k] = cur.real("point coordinate");
      if (!std::isfinite(p[k])) cur.fail("point " + str(i) + ": NaN/Inf coordinate");
    }
    mesh.points.push_back(p);
  }
}

void read_index_list(TextCursor& cur, std::int64_t n, std::vector<std::int64_t>& out,
                     const char* what) {
  out.reserve(capped_reserve(n, cur.remaining_bytes(), 2));
  for (std::int64_t i = 0; i < n; ++i) out.push_back(cur.integer(what));
}

Cells read_cells(TextCursor& cur) {
  Cells cells;
  cells.line = cur.line();
  const std::int64_t a = cur.count("number of cells");
  const std::int64_t b = cur.count("size of the cell list");
  if (cur.peek() == "OFFSETS") {
    // VTK 5.1: "CELLS <offsets> <connectivity>", then two typed arrays.
    (void)cur.next();
    (void)cur.next();  // offsets type
    cells.offsets.clear();
    read_index_list(cur, a, cells.offsets, "cell offset");
    cur.expect("CONNECTIVITY");
    (void)cur.next();
    read_index_list(cur, b, cells.connectivity, "cell point index");
    if (cells.offsets.empty() || cells.offsets.front() != 0 ||
        cells.offsets.back() != static_cast<std::int64_t>(cells.connectivity.size())) {
      cur.fail_at(cells.line, "CELLS offsets do not match the connectivity size " + str(b));
    }
    for (std::size_t i = 1; i < cells.offsets.size(); ++i) {
      if (cells.offsets[i] < cells.offsets[i - 1]) {
        cur.fail_at(cells.line, "CELLS offsets decrease at cell " + str(std::int64_t(i) - 1));
      }
    }
    return cells;
  }
  // Classic layout: each cell is "k i0 ... i(k-1)"; b counts all integers including the k's.
  cells.offsets.reserve(capped_reserve(a, cur.remaining_bytes(), 2) + 1);
  cells.connectivity.reserve(capped_reserve(b, cur.remaining_bytes(), 2));
  std::int64_t used = 0;
  for (std::int64_t i = 0; i < a; ++i) {
    const std::int64_t k = cur.integer("cell point count");
    if (k < 0 || used + 1 + k > b) {
      cur.fail("cell " + str(i) + ": point count " + str(k) + " overruns the declared list size " +
               str(b) + " (wrong counts)");
    }
    for (std::int64_t j = 0; j < k; ++j)
      cells.connectivity.push_back(cur.integer("cell point index"));
    used += 1 + k;
    cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
  }
  if (used != b) {
    cur.fail_at(cells.line, "CELLS declares a list size of " + str(b) + " but the " + str(a) +
                                " cells use " + str(used) + " (wrong counts)");
  }
  return cells;
}

// Skips "FIELD name n" followed by n arrays "name components tuples type values...".
void skip_field(TextCursor& cur) {
  (void)cur.next();
  const std::int64_t arrays = cur.count("number of field arrays");
  for (std::int64_t a = 0; a < arrays; ++a) {
    (void)cur.next();
    const std::int64_t components = cur.count("field components");
    const std::int64_t tuples = cur.count("field tuples");
    (void)cur.next();
    for (std::int64_t v = 0; v < components * tuples; ++v) (void)cur.real("field value");
  }
}

}  // namespace

LoadedMesh read_vtk_legacy(std::string_view content, std::string_view source_name) {
  TextCursor cur(content, source_name);
  LoadedMesh out;
  out.report.format = "vtk";
  const std::string_view header = cur.take_line();
  if (header.find("vtk DataFile") == std::string_view::npos) {
    cur.fail("not a legacy VTK file (first line must be '# vtk DataFile Version x.y')");
  }
  (void)cur.take_line();  // free-form title
  const std::string_view encoding = cur.next();
  if (encoding == "BINARY") {
    cur.fail("binary legacy VTK files are not supported; save the mesh as ASCII");
  }
  if (encoding != "ASCII") {
    cur.fail("expected ASCII or BINARY on line 3, found '" + std::string(encoding.substr(0, 40)) +
             "'");
  }
  cur.expect("DATASET");
  const std::string_view dataset = cur.next();
  if (dataset != "UNSTRUCTURED_GRID") {
    cur.fail("unsupported VTK dataset '" + std::string(dataset.substr(0, 40)) +
             "' (only UNSTRUCTURED_GRID holds tetrahedra)");
  }

  bool have_points = false;
  bool have_cells = false;
  Cells cells;
  std::vector<std::int64_t> types;
  int types_line = 0;
  while (!cur.at_end()) {
    const std::string_view keyword = cur.next();
    if (keyword == "POINTS") {
      if (have_points) cur.fail("second POINTS section");
      read_points(cur, out.mesh);
      have_points = true;
    } else if (keyword == "CELLS") {
      if (have_cells) cur.fail("second CELLS section");
      cells = read_cells(cur);
      have_cells = true;
    } else if (keyword == "CELL_TYPES") {
      types_line = cur.line();
      const std::int64_t n = cur.count("number of cell types");
      read_index_list(cur, n, types, "cell type");
    } else if (keyword == "FIELD") {
      skip_field(cur);
    } else if (keyword == "METADATA") {
      // Ends at the first blank line (at_end() would skip it as whitespace).
      cur.skip_line();
      while (cur.remaining_bytes() > 0 &&
             cur.take_line().find_first_not_of(" \t\r") != std::string_view::npos) {
      }
    } else if (keyword == "POINT_DATA" || keyword == "CELL_DATA") {
      break;  // attributes follow; the geometry is complete
    } else {
      cur.fail("unexpected keyword '" + std::string(keyword.substr(0, 40)) + "'");
    }
  }
  if (!have_points) cur.fail("no POINTS section");
  if (!have_cells) cur.fail("no CELLS section");
  if (types_line == 0) cur.fail("no CELL_TYPES section");
  const std::size_t cell_count = cells.offsets.size() - 1;
  if (types.size() != cell_count) {
    cur.fail_at(types_line, "CELL_TYPES lists " + str(std::int64_t(types.size())) + " types for " +
                                str(std::int64_t(cell_count)) + " cells");
  }

  const auto point_count = static_cast<std::int64_t>(out.mesh.points.size());
  auto index = [&](std::size_t cell, std::int64_t i) {
    if (i < 0 || i >= point_count) {
      cur.fail_at(cells.line, "cell " + str(std::int64_t(cell)) + ": point index " + str(i) +
                                  " out of range (" + str(point_count) + " points)");
    }
    return static_cast<Index>(i);
  };
  for (std::size_t c = 0; c < cell_count; ++c) {
    const auto begin = static_cast<std::size_t>(cells.offsets[c]);
    const auto size = static_cast<std::size_t>(cells.offsets[c + 1]) - begin;
    const std::int64_t* ids = cells.connectivity.data() + begin;
    if (types[c] == detail::kVtkTetra || types[c] == detail::kVtkTriangle) {
      const std::size_t expected = types[c] == detail::kVtkTetra ? 4 : 3;
      if (size != expected) {
        cur.fail_at(cells.line, "cell " + str(std::int64_t(c)) + ": type " + str(types[c]) +
                                    " needs " + str(std::int64_t(expected)) + " points, has " +
                                    str(std::int64_t(size)));
      }
      if (expected == 4) {
        out.mesh.tets.push_back(
            {index(c, ids[0]), index(c, ids[1]), index(c, ids[2]), index(c, ids[3])});
      } else {
        out.mesh.given_triangles.push_back({index(c, ids[0]), index(c, ids[1]), index(c, ids[2])});
      }
    } else {
      ++out.report.dropped_non_tet_elements;
    }
  }
  return out;
}

}  // namespace hvss::mesh
