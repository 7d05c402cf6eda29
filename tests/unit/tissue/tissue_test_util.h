#pragma once
// Shared fixtures of the tissue tests: small box bodies and materials.

#include <Eigen/Dense>

#include <random>
#include <string>
#include <vector>

#include "server/tissue/body_spec.h"
#include "tests/unit/tissue/box_mesh.h"

namespace hvss::tissue::testing {

// Kidney-class soft tissue: 10 kPa, nearly incompressible, water density.
inline Material soft_material(double damping_s = 0) { return {1050, 10e3, 0.45, damping_s}; }
// 100x stiffer: its explicit stability limit is far below 2 ms.
inline Material stiff_material(double damping_s = 0) { return {1050, 1e6, 0.45, damping_s}; }

inline BodySpec box_body(std::string name, int nx, int ny, int nz, const Eigen::Vector3d& size,
                         const Material& material,
                         const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  BodySpec b;
  b.name = std::move(name);
  b.mesh = make_box_mesh(nx, ny, nz, size);
  for (auto& p : b.mesh.points) p += origin;
  b.surface = b.mesh.given_triangles;
  b.material = material;
  return b;
}

// Nodes of a body with x <= x_max (a clamped face).
inline std::vector<mesh::Index> nodes_with_x_below(const mesh::TetMesh& m, double x_max) {
  std::vector<mesh::Index> out;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    if (m.points[i].x() <= x_max) out.push_back(static_cast<mesh::Index>(i));
  }
  return out;
}

inline Eigen::Vector3d random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

// Barycentric weights of p in tetrahedron t of m, or nullopt-like: returns false if outside.
inline bool barycentric(const mesh::TetMesh& m, mesh::Index t, const Eigen::Vector3d& p,
                        Eigen::Vector4d& w) {
  const auto& tet = m.tets[t];
  Eigen::Matrix3d a;
  a.col(0) = m.points[tet[1]] - m.points[tet[0]];
  a.col(1) = m.points[tet[2]] - m.points[tet[0]];
  a.col(2) = m.points[tet[3]] - m.points[tet[0]];
  const Eigen::Vector3d l = a.inverse() * (p - m.points[tet[0]]);
  w = {1 - l.sum(), l[0], l[1], l[2]};
  return w.minCoeff() >= -1e-9;
}

// Bindings of every node of body `from` that lies inside a tetrahedron of body `to` (body
// indices in the model), to the first such tetrahedron, with the given stiffness [N/m].
inline std::vector<Binding> bind_inside(const BodySpec& to, int to_index, const BodySpec& from,
                                        int from_index, double stiffness) {
  std::vector<Binding> out;
  for (std::size_t i = 0; i < from.mesh.points.size(); ++i) {
    for (std::size_t t = 0; t < to.mesh.tets.size(); ++t) {
      Eigen::Vector4d w;
      if (barycentric(to.mesh, static_cast<mesh::Index>(t), from.mesh.points[i], w)) {
        out.push_back({from_index, static_cast<mesh::Index>(i), to_index,
                       static_cast<mesh::Index>(t), w, stiffness});
        break;
      }
    }
  }
  return out;
}

}  // namespace hvss::tissue::testing
