#include "common/mesh/boundary_surface.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>

#include "common/mesh/buckets.h"
#include "common/mesh/union_find.h"

namespace hvss::mesh {
namespace {

// Faces of tet (0,1,2,3), each listed with the vertex opposite to it.
constexpr int kFaces[4][4] = {{1, 2, 3, 0}, {0, 2, 3, 1}, {0, 1, 3, 2}, {0, 1, 2, 3}};

}  // namespace

BoundarySurface extract_boundary(const TetMesh& mesh) {
  BoundarySurface out;

  // Shared faces are found among the faces with the same smallest vertex.
  const std::size_t vertex_count = mesh.points.size();
  const std::size_t face_count = mesh.tets.size() * 4;
  std::vector<std::array<Index, 3>> keys(face_count);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      auto& key = keys[4 * t + static_cast<std::size_t>(f)];
      key = {mesh.tets[t][kFaces[f][0]], mesh.tets[t][kFaces[f][1]], mesh.tets[t][kFaces[f][2]]};
      std::sort(key.begin(), key.end());
    }
  }
  const Buckets by_first =
      bucket_by(vertex_count, face_count, [&](std::size_t i) { return keys[i][0]; });
  std::size_t overshared_faces = 0;
  std::vector<std::uint32_t> group;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    group.assign(by_first.order.begin() + by_first.start[v],
                 by_first.order.begin() + by_first.start[v + 1]);
    // Ties broken by face id keep the output independent of std::sort's internals.
    std::sort(group.begin(), group.end(), [&](std::uint32_t x, std::uint32_t y) {
      return std::tie(keys[x][1], keys[x][2], x) < std::tie(keys[y][1], keys[y][2], y);
    });
    for (std::size_t i = 0; i < group.size();) {
      std::size_t j = i + 1;
      while (j < group.size() && keys[group[j]] == keys[group[i]]) ++j;
      if (j - i == 1) {
        const Tet& tet = mesh.tets[group[i] / 4];
        const int* f = kFaces[group[i] % 4];
        Triangle tri = {tet[f[0]], tet[f[1]], tet[f[2]]};
        // Outward means the opposite vertex lies behind the triangle's plane.
        const auto& p = mesh.points;
        if (signed_volume(p[tri[0]], p[tri[1]], p[tri[2]], p[tet[f[3]]]) > 0) {
          std::swap(tri[1], tri[2]);
        }
        out.triangles.push_back(tri);
      } else if (j - i > 2) {
        ++overshared_faces;
      }
      i = j;
    }
  }

  // Edge use counts give closed / edge-manifold; corner fans give vertex-manifold.
  const std::size_t n = out.triangles.size();
  // Edge e = 3 t + k runs from corner k to corner k + 1 of triangle t.
  auto edge_ends = [&](std::size_t e) {
    const Triangle& tri = out.triangles[e / 3];
    const Index a = tri[e % 3];
    const Index b = tri[(e + 1) % 3];
    return std::pair{std::min(a, b), std::max(a, b)};
  };
  const Buckets by_low =
      bucket_by(vertex_count, 3 * n, [&](std::size_t e) { return edge_ends(e).first; });

  // Corner (t, k) is vertex k of triangle t. Two triangles sharing a manifold edge join the
  // corners at both its ends, so each vertex's corners form one set per fan around it.
  UnionFind corners(3 * n);
  UnionFind pieces(n);
  auto corner_of = [&](std::size_t t, Index v) {
    const Triangle& tri = out.triangles[t];
    const std::size_t k = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
    return 3 * t + k;
  };
  std::size_t open_edges = 0;
  std::size_t overshared_edges = 0;
  std::size_t misoriented_edges = 0;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    group.assign(by_low.order.begin() + by_low.start[v],
                 by_low.order.begin() + by_low.start[v + 1]);
    std::sort(group.begin(), group.end(), [&](std::uint32_t x, std::uint32_t y) {
      return std::pair{edge_ends(x).second, x} < std::pair{edge_ends(y).second, y};
    });
    for (std::size_t i = 0; i < group.size();) {
      const auto [a, b] = edge_ends(group[i]);
      std::size_t j = i + 1;
      while (j < group.size() && edge_ends(group[j]).second == b) ++j;
      const std::size_t uses = j - i;
      for (std::size_t k = i + 1; k < j; ++k) pieces.unite(group[i] / 3, group[k] / 3);
      if (uses == 1) {
        ++open_edges;
      } else if (uses > 2) {
        ++overshared_edges;
      } else {
        const std::size_t t0 = group[i] / 3;
        const std::size_t t1 = group[i + 1] / 3;
        // Consistent orientation walks a shared edge in opposite directions.
        const bool forward0 = out.triangles[t0][group[i] % 3] == a;
        const bool forward1 = out.triangles[t1][group[i + 1] % 3] == a;
        if (forward0 == forward1) ++misoriented_edges;
        corners.unite(corner_of(t0, a), corner_of(t1, a));
        corners.unite(corner_of(t0, b), corner_of(t1, b));
      }
      i = j;
    }
  }

  // A vertex is pinched when its corners fall into more than one fan.
  const Buckets by_vertex =
      bucket_by(vertex_count, 3 * n, [&](std::size_t c) { return out.triangles[c / 3][c % 3]; });
  std::size_t pinched_vertices = 0;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const auto first = by_vertex.start[v];
    for (auto c = first + 1; c < by_vertex.start[v + 1]; ++c) {
      if (corners.find(by_vertex.order[c]) != corners.find(by_vertex.order[first])) {
        ++pinched_vertices;
        break;
      }
    }
  }

  std::size_t roots = 0;
  for (std::size_t t = 0; t < n; ++t) roots += pieces.find(t) == t ? 1 : 0;
  out.components = static_cast<int>(roots);
  out.closed = n > 0 && open_edges == 0 && overshared_edges == 0;
  out.manifold = n > 0 && overshared_edges == 0 && pinched_vertices == 0 &&
                 misoriented_edges == 0 && overshared_faces == 0;
  out.watertight = out.closed && misoriented_edges == 0 && overshared_faces == 0;
  out.pinched_vertices = static_cast<int>(pinched_vertices);

  std::vector<std::string> problems;
  auto add = [&](std::size_t count, const std::string& what) {
    if (count > 0) problems.push_back(std::to_string(count) + " " + what);
  };
  if (n == 0) problems.emplace_back("the mesh has no boundary faces");
  add(open_edges, "boundary edges are used by 1 triangle");
  add(overshared_edges, "boundary edges are used by more than 2 triangles");
  add(pinched_vertices, "vertices join separate surface sheets (non-manifold vertex)");
  add(misoriented_edges, "edges join triangles of opposite orientation");
  add(overshared_faces, "faces are shared by more than 2 tetrahedra");
  for (std::size_t i = 0; i < problems.size(); ++i) {
    out.problem += (i > 0 ? "; " : "") + problems[i];
  }
  return out;
}

std::vector<Index> surface_nodes(const BoundarySurface& surface) {
  std::vector<Index> nodes;
  nodes.reserve(surface.triangles.size() * 3);
  for (const Triangle& t : surface.triangles) nodes.insert(nodes.end(), t.begin(), t.end());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

}  // namespace hvss::mesh
