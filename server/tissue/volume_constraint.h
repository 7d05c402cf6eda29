#pragma once
// Volume constraint of Teschner et al. 2004, Eq. (5): C = (V - V0) / V0 for a tetrahedron.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <span>

#include "common/mesh/tet_mesh.h"

namespace hvss::tissue {

struct VolumeConstraint {
  static constexpr std::size_t kNodes = 4;
  // Ordered so that the rest signed volume is positive (the builder swaps two nodes of
  // left-handed tetrahedra); an inverted element then has C < -1 and is pushed back.
  std::array<mesh::Index, 4> nodes;
  double rest;       // V0 > 0 [m^3]
  double stiffness;  // k [J]
  double damping;    // k_d [J s]

  // Returns C. V = (x1 - x0) x (x2 - x0) . (x3 - x0) / 6; dV/dx1 = (x2-x0) x (x3-x0) / 6 and
  // cyclically, dV/dx0 = -(dV/dx1 + dV/dx2 + dV/dx3).
  double evaluate(std::span<const Eigen::Vector3d> x, std::array<Eigen::Vector3d, 4>& grad) const {
    const Eigen::Vector3d& x0 = x[nodes[0]];
    const Eigen::Vector3d e1 = x[nodes[1]] - x0;
    const Eigen::Vector3d e2 = x[nodes[2]] - x0;
    const Eigen::Vector3d e3 = x[nodes[3]] - x0;
    const double s = 1.0 / (6.0 * rest);
    grad[1] = e2.cross(e3) * s;
    grad[2] = e3.cross(e1) * s;
    grad[3] = e1.cross(e2) * s;
    grad[0] = -(grad[1] + grad[2] + grad[3]);
    return e1.dot(grad[1]) - 1.0;  // (V - V0) / V0 = e1 . (e2 x e3) / (6 V0) - 1
  }
};

}  // namespace hvss::tissue
