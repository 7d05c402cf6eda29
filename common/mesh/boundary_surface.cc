#include "common/mesh/boundary_surface.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>

namespace hvss::mesh {
namespace {

// Faces of tet (0,1,2,3), each listed with the vertex opposite to it.
constexpr int kFaces[4][4] = {{1, 2, 3, 0}, {0, 2, 3, 1}, {0, 1, 3, 2}, {0, 1, 2, 3}};

struct FaceRecord {
  std::array<Index, 3> key;  // sorted vertex indices
  std::int32_t tet;
  std::int8_t face;
  bool operator<(const FaceRecord& o) const { return key < o.key; }
};

struct EdgeRecord {
  std::uint64_t key;  // (min << 32) | max
  std::int32_t triangle;
  bool forward;  // the triangle walks the edge min -> max
  bool operator<(const EdgeRecord& o) const { return key < o.key; }
};

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace

BoundarySurface extract_boundary(const TetMesh& mesh) {
  BoundarySurface out;

  // Sorting the 4T face keys groups shared faces; unlike a hash map the result (and so the
  // triangle order) is deterministic, and it is as fast for 20k tets (about a millisecond).
  std::vector<FaceRecord> faces;
  faces.reserve(mesh.tets.size() * 4);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      std::array<Index, 3> key = {mesh.tets[t][kFaces[f][0]], mesh.tets[t][kFaces[f][1]],
                                  mesh.tets[t][kFaces[f][2]]};
      std::sort(key.begin(), key.end());
      faces.push_back({key, static_cast<std::int32_t>(t), static_cast<std::int8_t>(f)});
    }
  }
  std::sort(faces.begin(), faces.end());
  std::size_t overshared_faces = 0;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    if (j - i == 1) {
      const Tet& tet = mesh.tets[static_cast<std::size_t>(faces[i].tet)];
      const int* f = kFaces[faces[i].face];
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

  // Edge use counts give closed / edge-manifold; corner fans give vertex-manifold.
  const std::size_t n = out.triangles.size();
  std::vector<EdgeRecord> edges;
  edges.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(out.triangles[t][k]);
      const auto b = static_cast<std::uint32_t>(out.triangles[t][(k + 1) % 3]);
      const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      edges.push_back({key, static_cast<std::int32_t>(t), a < b});
    }
  }
  std::sort(edges.begin(), edges.end());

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
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const std::size_t uses = j - i;
    for (std::size_t k = i + 1; k < j; ++k) {
      pieces.unite(static_cast<std::size_t>(edges[i].triangle),
                   static_cast<std::size_t>(edges[k].triangle));
    }
    if (uses == 1) {
      ++open_edges;
    } else if (uses > 2) {
      ++overshared_edges;
    } else {
      const auto t0 = static_cast<std::size_t>(edges[i].triangle);
      const auto t1 = static_cast<std::size_t>(edges[i + 1].triangle);
      if (edges[i].forward == edges[i + 1].forward) ++misoriented_edges;
      const auto a = static_cast<Index>(edges[i].key >> 32);
      const auto b = static_cast<Index>(edges[i].key & 0xffffffffu);
      corners.unite(corner_of(t0, a), corner_of(t1, a));
      corners.unite(corner_of(t0, b), corner_of(t1, b));
    }
    i = j;
  }

  // Count fans per vertex: distinct corner sets sharing one vertex.
  std::vector<std::pair<Index, std::size_t>> vertex_fans;
  vertex_fans.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      vertex_fans.emplace_back(out.triangles[t][k], corners.find(3 * t + k));
    }
  }
  std::sort(vertex_fans.begin(), vertex_fans.end());
  vertex_fans.erase(std::unique(vertex_fans.begin(), vertex_fans.end()), vertex_fans.end());
  std::size_t pinched_vertices = 0;
  for (std::size_t i = 1; i < vertex_fans.size(); ++i) {
    // Count each pinched vertex once, at its second fan.
    if (vertex_fans[i].first == vertex_fans[i - 1].first &&
        (i < 2 || vertex_fans[i - 2].first != vertex_fans[i].first)) {
      ++pinched_vertices;
    }
  }

  std::size_t roots = 0;
  for (std::size_t t = 0; t < n; ++t) roots += pieces.find(t) == t ? 1 : 0;
  out.components = static_cast<int>(roots);
  out.closed = n > 0 && open_edges == 0 && overshared_edges == 0;
  out.manifold = n > 0 && overshared_edges == 0 && pinched_vertices == 0 &&
                 misoriented_edges == 0 && overshared_faces == 0;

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
