#pragma once
// Distance constraint of Teschner et al. 2004, Eq. (3): C = (|x_j - x_i| - L0) / L0 for an edge.

#include <Eigen/Core>

#include <array>
#include <span>

#include "common/mesh/tet_mesh.h"

namespace hvss::tissue {

struct DistanceConstraint {
  static constexpr std::size_t kNodes = 2;
  std::array<mesh::Index, 2> nodes;  // i, j
  double rest;                       // L0 [m]
  double stiffness;                  // k [J]
  double damping;                    // k_d [J s]

  // Returns C; grad[0] = dC/dx_i = -n / L0, grad[1] = dC/dx_j = n / L0 with n the unit direction
  // i -> j. A zero-length edge has no direction: its gradient is zero (no force, not NaN).
  double evaluate(std::span<const Eigen::Vector3d> x, std::array<Eigen::Vector3d, 2>& grad) const {
    const Eigen::Vector3d d = x[nodes[1]] - x[nodes[0]];
    const double len = d.norm();
    const double inv_rest = 1.0 / rest;
    grad[1] = len > 0 ? Eigen::Vector3d(d * (inv_rest / len)) : Eigen::Vector3d::Zero();
    grad[0] = -grad[1];
    return (len - rest) * inv_rest;
  }

  // Coefficient g of the curvature part of the energy Hessian, k C d2C/dx_j^2 =
  // g (I - n n^T) with g = k C / (L L0) (L = current length). It is positive semi-definite only
  // when the edge is stretched (C > 0); the implicit integrator keeps it then and drops it
  // otherwise (the PSD projection of the remainder, cf. Baraff & Witkin 1998, Sec. 5).
  double stretched_curvature(double c) const {
    return c > 0 ? stiffness * c / (rest * rest * (1 + c)) : 0.0;
  }
};

}  // namespace hvss::tissue
