#pragma once
// Area constraint of Teschner et al. 2004, Eq. (4): C = (A - A0) / A0 for a boundary triangle.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <span>

#include "common/mesh/tet_mesh.h"

namespace hvss::tissue {

struct AreaConstraint {
  static constexpr std::size_t kNodes = 3;
  std::array<mesh::Index, 3> nodes;
  double rest;       // A0 [m^2]
  double stiffness;  // k [J]
  double damping;    // k_d [J s]

  static double area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return 0.5 * (b - a).cross(c - a).norm();
  }

  // Returns C. With A = |c|/2, c = (x1 - x0) x (x2 - x0) and unit normal n = c/|c|,
  // dA/dx_k = 1/2 n x (x_{k+2} - x_{k+1}) (indices mod 3). A degenerate triangle has no normal:
  // zero gradient.
  double evaluate(std::span<const Eigen::Vector3d> x, std::array<Eigen::Vector3d, 3>& grad) const {
    const Eigen::Vector3d& x0 = x[nodes[0]];
    const Eigen::Vector3d& x1 = x[nodes[1]];
    const Eigen::Vector3d& x2 = x[nodes[2]];
    const Eigen::Vector3d c = (x1 - x0).cross(x2 - x0);
    const double twice_area = c.norm();
    const double inv_rest = 1.0 / rest;
    if (twice_area > 0) {
      const Eigen::Vector3d n = c * (0.5 * inv_rest / twice_area);  // n / (2 A0)
      grad[0] = n.cross(x2 - x1);
      grad[1] = n.cross(x0 - x2);
      grad[2] = n.cross(x1 - x0);
    } else {
      grad.fill(Eigen::Vector3d::Zero());
    }
    return (0.5 * twice_area - rest) * inv_rest;
  }
};

}  // namespace hvss::tissue
