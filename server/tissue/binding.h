#pragma once
// Zero-length spring between a node and a barycentric point of a tetrahedron of another body
// (the tumour embedded in the kidney). Energy 1/2 k |d|^2 with d = x_n - sum_i w_i x_{t_i}; it is
// a vector constraint whose Jacobian is the constant [I, -w_0 I, ..., -w_3 I], so its stiffness
// k J^T J is exact (no Gauss-Newton approximation).

#include <Eigen/Core>

#include <array>
#include <span>

#include "common/mesh/tet_mesh.h"

namespace hvss::tissue {

struct BindingSpring {
  mesh::Index node;                // global index of the bound node
  std::array<mesh::Index, 4> tet;  // global indices of the target tetrahedron
  Eigen::Vector4d weights;         // barycentric weights, sum 1
  double stiffness;                // k [N/m]
  double damping;                  // k_d [N s/m]

  // J y = y_n - sum_i w_i y_{t_i}, for positions or velocities alike.
  Eigen::Vector3d offset(std::span<const Eigen::Vector3d> y) const {
    return y[node] - weights[0] * y[tet[0]] - weights[1] * y[tet[1]] - weights[2] * y[tet[2]] -
           weights[3] * y[tet[3]];
  }
};

}  // namespace hvss::tissue
