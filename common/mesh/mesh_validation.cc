#include "common/mesh/mesh_validation.h"

#include "common/mesh/mesh_error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace hvss::mesh {
namespace {

[[noreturn]] void fail(std::string_view source, const std::string& message) {
  throw MeshError(std::string(source) + ": " + message);
}

template <std::size_t N>
void check_indices(std::string_view source, const std::vector<std::array<Index, N>>& elements,
                   std::size_t point_count, const char* kind) {
  for (std::size_t e = 0; e < elements.size(); ++e) {
    for (const Index i : elements[e]) {
      if (i < 0 || static_cast<std::size_t>(i) >= point_count) {
        fail(source, std::string(kind) + " " + std::to_string(e) + ": node index " +
                         std::to_string(i) + " out of range (" + std::to_string(point_count) +
                         " points)");
      }
    }
  }
}

double longest_edge(const TetMesh& mesh, const Tet& t) {
  double longest = 0;
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) {
      longest = std::max(longest, (mesh.points[t[a]] - mesh.points[t[b]]).squaredNorm());
    }
  }
  return std::sqrt(longest);
}

}  // namespace

LoadReport validate_and_repair(TetMesh& mesh, std::string_view source_name) {
  LoadReport report;
  if (mesh.tets.empty()) fail(source_name, "the mesh has no tetrahedra");
  if (mesh.points.size() > static_cast<std::size_t>(INT32_MAX)) {
    fail(source_name, "too many points for 32-bit indices");
  }
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    if (!mesh.points[i].allFinite()) {
      fail(source_name, "point " + std::to_string(i) + ": NaN/Inf coordinate");
    }
  }
  check_indices(source_name, mesh.tets, mesh.points.size(), "tet");
  check_indices(source_name, mesh.given_triangles, mesh.points.size(), "triangle");

  // Degenerate before inverted: a flat tet has no orientation to repair. The test is relative to
  // the tet's own longest edge so graded meshes (small tets in detailed regions) are not flagged.
  std::size_t degenerate = 0;
  std::size_t first_degenerate = 0;
  double first_volume = 0;
  double first_edge = 0;
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) {
    Tet& t = mesh.tets[e];
    const double v =
        signed_volume(mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]);
    const double edge = longest_edge(mesh, t);
    if (!(std::abs(v) > kDegenerateVolumeRatio * edge * edge * edge)) {
      if (degenerate++ == 0) {
        first_degenerate = e;
        first_volume = v;
        first_edge = edge;
      }
    } else if (v < 0) {
      std::swap(t[2], t[3]);
      ++report.reoriented_tets;
    }
  }
  if (degenerate > 0) {
    std::string msg = "tet " + std::to_string(first_degenerate) + " is degenerate (volume " +
                      std::to_string(first_volume) + ", longest edge " +
                      std::to_string(first_edge) + ")";
    if (degenerate > 1) msg += "; " + std::to_string(degenerate - 1) + " more degenerate tets";
    fail(source_name, msg);
  }
  if (report.reoriented_tets > 0) {
    report.warnings.push_back("reoriented " + std::to_string(report.reoriented_tets) +
                              " inverted tetrahedra");
  }

  // Drop points no tet uses: they carry no mass or stiffness and would only confuse the solver.
  std::vector<bool> used(mesh.points.size(), false);
  for (const Tet& t : mesh.tets) {
    for (const Index i : t) used[static_cast<std::size_t>(i)] = true;
  }
  std::vector<Index> remap(mesh.points.size(), -1);
  Index next = 0;
  for (std::size_t i = 0; i < remap.size(); ++i) {
    if (used[i]) {
      mesh.points[static_cast<std::size_t>(next)] = mesh.points[i];
      remap[i] = next++;
    }
  }
  report.dropped_points = static_cast<int>(mesh.points.size()) - next;
  if (report.dropped_points > 0) {
    mesh.points.resize(static_cast<std::size_t>(next));
    for (Tet& t : mesh.tets) {
      for (Index& i : t) i = remap[static_cast<std::size_t>(i)];
    }
    const auto before = mesh.given_triangles.size();
    std::erase_if(mesh.given_triangles, [&](Triangle& tri) {
      for (Index& i : tri) {
        i = remap[static_cast<std::size_t>(i)];
        if (i < 0) return true;
      }
      return false;
    });
    std::string msg = "dropped " + std::to_string(report.dropped_points) + " unreferenced points";
    if (const auto removed = before - mesh.given_triangles.size(); removed > 0) {
      msg += " and " + std::to_string(removed) + " triangles that used them";
    }
    report.warnings.push_back(msg);
  }
  return report;
}

}  // namespace hvss::mesh
