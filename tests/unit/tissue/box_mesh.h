#pragma once
// Test and benchmark meshes made in code, so the tissue model does not wait for the real kidney
// mesh: a box of nx x ny x nz cells, each split into 5 tetrahedra (alternating by cell parity
// so that face diagonals match and the mesh is conforming), with its outward boundary.
// make_box_mesh(20, 11, 6, {0.11, 0.06, 0.03}) is kidney-sized: 110 x 60 x 30 mm,
// 1764 points, 6600 tetrahedra.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <map>
#include <vector>

#include "common/mesh/tet_mesh.h"

namespace hvss::tissue::testing {

// Boundary triangles of a tetrahedral mesh, oriented outward (faces used by exactly one
// tetrahedron, wound so that the normal points away from it).
inline std::vector<mesh::Triangle> boundary_triangles(const mesh::TetMesh& m) {
  std::map<std::array<mesh::Index, 3>, std::pair<int, mesh::Triangle>> faces;
  for (mesh::Tet t : m.tets) {
    if (mesh::signed_volume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]) < 0) {
      std::swap(t[2], t[3]);
    }
    const mesh::Triangle local[4] = {
        {t[1], t[2], t[3]}, {t[0], t[3], t[2]}, {t[0], t[1], t[3]}, {t[0], t[2], t[1]}};
    for (const mesh::Triangle& f : local) {
      std::array<mesh::Index, 3> key = f;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = faces.try_emplace(key, 0, f);
      ++it->second.first;
    }
  }
  std::vector<mesh::Triangle> out;
  for (const auto& [key, value] : faces) {
    if (value.first == 1) out.push_back(value.second);
  }
  return out;
}

// Box [0, size.x] x [0, size.y] x [0, size.z] with (nx+1)(ny+1)(nz+1) points; given_triangles
// holds its outward boundary.
inline mesh::TetMesh make_box_mesh(int nx, int ny, int nz, const Eigen::Vector3d& size) {
  mesh::TetMesh m;
  auto id = [&](int i, int j, int k) {
    return static_cast<mesh::Index>((k * (ny + 1) + j) * (nx + 1) + i);
  };
  for (int k = 0; k <= nz; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        m.points.emplace_back(size.x() * i / nx, size.y() * j / ny, size.z() * k / nz);
      }
    }
  }
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        mesh::Index c[8];  // corner b = bx + 2 by + 4 bz
        for (int b = 0; b < 8; ++b) c[b] = id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
        const bool even = (i + j + k) % 2 == 0;
        const int corners_even[4] = {0, 3, 5, 6};
        const int corners_odd[4] = {1, 2, 4, 7};
        const int* corner = even ? corners_even : corners_odd;
        const int* centre = even ? corners_odd : corners_even;
        for (int a = 0; a < 4; ++a) {
          const int b = corner[a];
          m.tets.push_back({c[b], c[b ^ 1], c[b ^ 2], c[b ^ 4]});
        }
        m.tets.push_back({c[centre[0]], c[centre[1]], c[centre[2]], c[centre[3]]});
      }
    }
  }
  for (mesh::Tet& t : m.tets) {
    if (mesh::signed_volume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]) < 0) {
      std::swap(t[2], t[3]);
    }
  }
  m.given_triangles = boundary_triangles(m);
  return m;
}

}  // namespace hvss::tissue::testing
