#include "common/mesh/pinched_vertices.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>

#include "common/mesh/buckets.h"
#include "common/mesh/union_find.h"

namespace hvss::mesh {
namespace {

using Pair = std::pair<Index, Index>;

Pair ordered(Index a, Index b) { return {std::min(a, b), std::max(a, b)}; }

// Pieces of the mesh joined through shared points (a part held only by one point is its own
// piece once that point is split).
int pieces(const TetMesh& m) {
  UnionFind points(m.points.size());
  for (const Tet& t : m.tets) {
    for (int k = 1; k < 4; ++k)
      points.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[k]));
  }
  std::vector<std::uint8_t> used(m.points.size(), 0);
  for (const Tet& t : m.tets) {
    for (Index i : t) used[static_cast<std::size_t>(i)] = 1;
  }
  int roots = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) roots += used[i] && points.find(i) == i ? 1 : 0;
  return roots;
}

}  // namespace

PinchRepair split_pinched_vertices(TetMesh& mesh) {
  PinchRepair out;
  out.pieces_before = pieces(mesh);
  const std::size_t vertex_count = mesh.points.size();
  // Corner c = 4 t + k is vertex k of tetrahedron t.
  const Buckets by_vertex = bucket_by(vertex_count, 4 * mesh.tets.size(),
                                      [&](std::size_t c) { return mesh.tets[c / 4][c % 4]; });
  std::vector<std::pair<Pair, std::size_t>> faces;  // the faces through v: other two vertices
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const auto begin = by_vertex.start[v], end = by_vertex.start[v + 1];
    const std::size_t n = end - begin;
    if (n < 2) continue;
    // Fans around v: two of its tetrahedra sharing a face through v are one fan.
    faces.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const Tet& t = mesh.tets[by_vertex.order[begin + k] / 4];
      std::array<Index, 3> others;
      for (int a = 0, o = 0; a < 4; ++a) {
        if (t[static_cast<std::size_t>(a)] != static_cast<Index>(v)) {
          others[static_cast<std::size_t>(o++)] = t[static_cast<std::size_t>(a)];
        }
      }
      faces.push_back({ordered(others[0], others[1]), k});
      faces.push_back({ordered(others[0], others[2]), k});
      faces.push_back({ordered(others[1], others[2]), k});
    }
    std::sort(faces.begin(), faces.end());
    UnionFind fans(n);
    for (std::size_t i = 1; i < faces.size(); ++i) {
      if (faces[i].first == faces[i - 1].first) fans.unite(faces[i].second, faces[i - 1].second);
    }
    // The first fan (of the first tetrahedron) keeps v; each other fan gets a copy.
    std::map<std::size_t, Index> copy_of_root;
    const std::size_t keep = fans.find(0);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t root = fans.find(k);
      if (root == keep) continue;
      auto [it, fresh] = copy_of_root.try_emplace(root, static_cast<Index>(mesh.points.size()));
      if (fresh) {
        mesh.points.push_back(mesh.points[v]);
        ++out.added_points;
      }
      const std::uint32_t corner = by_vertex.order[begin + k];
      mesh.tets[corner / 4][corner % 4] = it->second;
    }
    if (copy_of_root.empty()) continue;
    out.split.push_back(static_cast<Index>(v));
    // A given triangle through v follows the tetrahedron that has it as a face.
    for (Triangle& tri : mesh.given_triangles) {
      const auto at = std::find(tri.begin(), tri.end(), static_cast<Index>(v));
      if (at == tri.end()) continue;
      std::array<Index, 2> others;
      for (int a = 0, o = 0; a < 3; ++a) {
        if (tri[static_cast<std::size_t>(a)] != static_cast<Index>(v)) {
          others[static_cast<std::size_t>(o++)] = tri[static_cast<std::size_t>(a)];
        }
      }
      const Pair key = ordered(others[0], others[1]);
      const auto f = std::lower_bound(faces.begin(), faces.end(), std::pair{key, std::size_t{0}});
      if (f == faces.end() || f->first != key) continue;
      const std::uint32_t corner = by_vertex.order[begin + f->second];
      *at = mesh.tets[corner / 4][corner % 4];
    }
  }
  out.pieces_after = pieces(mesh);
  return out;
}

}  // namespace hvss::mesh
