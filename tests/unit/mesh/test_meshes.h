#pragma once
// Small meshes built in code for the mesh tests.

#include "common/mesh/tet_mesh.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace hvss::mesh::testing {

// n x n x n grid of cubes of edge h, each split into the 6 Kuhn tetrahedra around its main
// diagonal, which makes the split conforming across neighbouring cubes. Orientation is mixed on
// purpose (validation repairs it); total volume is (n h)^3.
inline TetMesh kuhn_grid(int n, double h = 1.0) {
  TetMesh mesh;
  const int m = n + 1;
  auto id = [m](int x, int y, int z) { return static_cast<Index>(x + m * (y + m * z)); };
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) mesh.points.emplace_back(x * h, y * h, z * h);
  constexpr std::array<std::array<int, 3>, 6> kPerms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        for (const auto& perm : kPerms) {
          std::array<int, 3> c = {x, y, z};
          Tet t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int k = 0; k < 3; ++k) {
            ++c[perm[k]];
            t[k + 1] = id(c[0], c[1], c[2]);
          }
          mesh.tets.push_back(t);
        }
  return mesh;
}

inline double total_volume(const TetMesh& mesh) {
  double v = 0;
  for (const Tet& t : mesh.tets) {
    v += signed_volume(mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]);
  }
  return v;
}

// Two positively oriented tets sharing face (0,1,2): points 0..4.
inline TetMesh two_tets() {
  TetMesh mesh;
  mesh.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}};
  mesh.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
  return mesh;
}

// Unit Kuhn cubes (kuhn_grid(1), orientation mixed likewise) at the given integer corners, points
// shared where the cubes meet.
inline TetMesh unit_cubes(const std::vector<Eigen::Vector3i>& corners) {
  TetMesh out;
  std::map<std::array<int, 3>, Index> index;
  const TetMesh unit = kuhn_grid(1);
  for (const Eigen::Vector3i& c : corners) {
    for (const Tet& t : unit.tets) {
      Tet mapped;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = unit.points[t[k]] + c.cast<double>();
        const std::array<int, 3> key{static_cast<int>(p.x()), static_cast<int>(p.y()),
                                     static_cast<int>(p.z())};
        const auto [it, fresh] = index.try_emplace(key, static_cast<Index>(out.points.size()));
        if (fresh) out.points.push_back(p);
        mapped[k] = it->second;
      }
      out.tets.push_back(mapped);
    }
  }
  return out;
}

}  // namespace hvss::mesh::testing
