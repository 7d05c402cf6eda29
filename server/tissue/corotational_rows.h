#pragma once
// The corotational tetrahedra's part of the linearised system's CG product (linearised_system.h),
// stored four elements to a pack in structure-of-arrays form, so that the product runs four
// elements per vector instruction; so does the linearisation that writes them.
//
// A corotational tetrahedron's warped stiffness (c_d damping_s + c_k) K_w (corotational_tet.h):
//   (A p)_i = ((H + H^T) + ratio tr(H) I) c_i,   H = sum_j p_j c_j^T,
// with the rotated gradients c scaled by sqrt(V0 mu (c_d damping_s + c_k)), ratio = lambda / mu,
// and c_0 = -(c_1 + c_2 + c_3) not stored. One element is 54 multiply-adds on 3x3 values; in
// array-of-structures form the compiler can vectorise nothing wider than a 3-vector, while in
// lanes of four elements every one of those operations is one instruction (AVX2) for four
// elements (docs/PERFORMANCE.md). The gather of p and the scatter to y stay
// scalar: elements share nodes, and a scatter in element order needs no colouring.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "common/mesh/tet_mesh.h"
#include "server/tissue/active_set.h"
#include "server/tissue/corotational_tet.h"
#include "server/tissue/system_coefficients.h"

namespace hvss::tissue {

// One element's row, as linearise() writes it and galerkin() / assembled() read it.
struct CorotationalRow {
  std::array<mesh::Index, 4> nodes;
  std::array<Eigen::Vector3d, 3> c;  // scaled rotated gradients of nodes 1..3
  double ratio;                      // lambda / mu
};

class CorotationalRows {
 public:
  static constexpr std::size_t kLanes = 4;

  // The linearisation of the tetrahedra `which` of `tets` at (x, v), their rotations current
  // (CorotationalTet::update_rotation): f += the elastic and damping forces, kv += K v unless kv
  // is empty, diag += the upper triangles of the diagonal blocks of A = coef.damping D +
  // coef.stiffness K, and one row per element of `which`, in its order. The same algebra as
  // CorotationalTet::evaluate_rotated and warped_stress, four elements per pass.
  void linearise(std::span<const CorotationalTet> tets, IndexList which,
                 std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                 SystemCoefficients coef, std::span<Eigen::Vector3d> f,
                 std::span<Eigen::Vector3d> kv, std::span<Eigen::Matrix3d> diag);

  std::size_t size() const { return size_; }
  CorotationalRow row(std::size_t e) const;

  // y += sum_e A_e p over the rows.
  void add_product(std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y) const;

 private:
  // Room for n rows, for linearise() to fill.
  void resize(std::size_t n);

  // Lane l of a pack is row kLanes * pack + l; the padding lanes of the last pack are zero rows
  // on node 0.
  struct Pack {
    alignas(32) std::array<std::array<double, kLanes>, 9> c;  // c[3 j + axis][lane]
    alignas(32) std::array<double, kLanes> ratio;
    std::array<std::array<mesh::Index, kLanes>, 4> nodes;  // nodes[a][lane]
  };
  std::vector<Pack> packs_;
  std::size_t size_ = 0;
};

}  // namespace hvss::tissue
