#pragma once
// Closed test surfaces built in code (shared by collision_test and bench/collision/):
// a geodesic icosphere (20 n^2 triangles) and a box with every face split into an n x n grid
// (12 n^2 triangles; a thin box is the "slab"). Both wind outward (counter-clockwise seen from
// outside). Vertices on shared edges are generated from one canonical integer key, so they are
// bit-identical and the surfaces are exactly closed.

#include "common/mesh/tet_mesh.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace hvss::collision::test {

struct SurfaceMesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<mesh::Triangle> triangles;
};

// Geodesic sphere: each icosahedron face split into n^2 triangles, projected to radius r.
inline SurfaceMesh icosphere(const Eigen::Vector3d& centre, double r, int n) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  const std::array<Eigen::Vector3d, 12> ico = {
      Eigen::Vector3d(-1, g, 0),  Eigen::Vector3d(1, g, 0),   Eigen::Vector3d(-1, -g, 0),
      Eigen::Vector3d(1, -g, 0),  Eigen::Vector3d(0, -1, g),  Eigen::Vector3d(0, 1, g),
      Eigen::Vector3d(0, -1, -g), Eigen::Vector3d(0, 1, -g),  Eigen::Vector3d(g, 0, -1),
      Eigen::Vector3d(g, 0, 1),   Eigen::Vector3d(-g, 0, -1), Eigen::Vector3d(-g, 0, 1)};
  const std::array<std::array<int, 3>, 20> faces = {
      {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
       {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}}};
  SurfaceMesh out;
  // Key: the point's integer barycentric weights over icosahedron vertices, sorted by vertex id.
  std::map<std::vector<std::pair<int, int>>, mesh::Index> ids;
  const auto vertex = [&](const std::array<int, 3>& f, int i, int j) {
    std::vector<std::pair<int, int>> key;
    const std::array<int, 3> w = {n - i - j, i, j};
    for (int k = 0; k < 3; ++k) {
      if (w[k] > 0) key.emplace_back(f[k], w[k]);
    }
    std::sort(key.begin(), key.end());
    const auto [it, inserted] = ids.try_emplace(key, static_cast<mesh::Index>(out.points.size()));
    if (inserted) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (const auto& [v, weight] : key) p += ico[v] * (static_cast<double>(weight) / n);
      out.points.push_back(centre + r * p.normalized());
    }
    return it->second;
  };
  for (const auto& f : faces) {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; i + j < n; ++j) {
        out.triangles.push_back({vertex(f, i, j), vertex(f, i + 1, j), vertex(f, i, j + 1)});
        if (i + j + 2 <= n) {
          out.triangles.push_back(
              {vertex(f, i + 1, j), vertex(f, i + 1, j + 1), vertex(f, i, j + 1)});
        }
      }
    }
  }
  return out;
}

// Axis-aligned box [lo, hi], each face an n x n grid of quads split into two triangles.
inline SurfaceMesh box_surface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n) {
  SurfaceMesh out;
  std::map<std::array<int, 3>, mesh::Index> ids;
  const auto vertex = [&](const std::array<int, 3>& ijk) {
    const auto [it, inserted] = ids.try_emplace(ijk, static_cast<mesh::Index>(out.points.size()));
    if (inserted) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * ijk[k] / n;
      out.points.push_back(p);
    }
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (const int side : {0, n}) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          std::array<int, 3> c00{}, c10{}, c11{}, c01{};
          for (auto* c : {&c00, &c10, &c11, &c01}) (*c)[axis] = side;
          c00[u] = a, c00[v] = b;
          c10[u] = a + 1, c10[v] = b;
          c11[u] = a + 1, c11[v] = b + 1;
          c01[u] = a, c01[v] = b + 1;
          // (u, v, axis) is right-handed, so u x v points along +axis: keep on the max side.
          if (side == n) {
            out.triangles.push_back({vertex(c00), vertex(c10), vertex(c11)});
            out.triangles.push_back({vertex(c00), vertex(c11), vertex(c01)});
          } else {
            out.triangles.push_back({vertex(c00), vertex(c11), vertex(c10)});
            out.triangles.push_back({vertex(c00), vertex(c01), vertex(c11)});
          }
        }
      }
    }
  }
  return out;
}

}  // namespace hvss::collision::test
