#pragma once
// The linear system of the linearised backward Euler step (Baraff & Witkin 1998, Eq. 6):
//   (M + h D + h^2 K) dv = h (f + h (df/dx) v) = h (f - h K v),
// kept matrix-free. K = -df/dx is the PSD Gauss-Newton stiffness sum_c k_c grad C_c grad C_c^T,
// plus the PSD part of the curvature term k C d2C of stretched edges (that of area and volume
// constraints is indefinite and left out), the exact k J^T J of bindings, the warped stiffness
// R K R^T of corotational tetrahedra (Müller & Gross 2004, corotational_tet.h) and, when given,
// the external (contact) stiffnesses on their nodes' diagonal blocks (their forces are the
// caller's, Loads::external_at; K v includes them). D = -df/dv = sum_c k_d,c grad C_c grad C_c^T
// (and damping_s R K R^T for the tetrahedra) is exact. Fixed nodes' rows and columns are zero
// (the "filter" of Baraff & Witkin, Sec. 5.3); the caller keeps their entries of the iterate at 0.
//
// linearise() is one pass over all constraints: the forces, K v, the block diagonal (block-Jacobi)
// and a compact cache of each constraint's nodes and gradient scaled by sqrt(c_d k_d + c_k k), so
// every CG product is a single stream over that cache. Matrix-free rather than an assembled
// block-sparse matrix (bench/tissue/assembled_system.h): at the kidney's iteration counts the
// assembly costs more than it saves (docs/PERFORMANCE.md).

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "server/tissue/constraint_set.h"
#include "server/tissue/corotational_rows.h"
#include "server/tissue/node_state.h"
#include "server/tissue/system_coefficients.h"

namespace hvss::tissue {

class CoarseSpace;
class CoarseBlocks;

class LinearisedSystem {
 public:
  // At state (x, v): f += internal forces (as ConstraintSet::add_forces); kv = K v unless empty;
  // caches A = coef.mass M + coef.damping D + coef.stiffness K.
  void linearise(const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<const double> mass,
                 std::span<const std::uint8_t> fixed, SystemCoefficients coef,
                 std::span<Eigen::Vector3d> f, std::span<Eigen::Vector3d> kv,
                 std::span<const ExternalStiffness> external = {});
  // The same over the constraints of `active` only, its frozen nodes (fixed or asleep: region
  // sleeping) removed from the system like fixed nodes; f and kv get only those constraints'
  // terms. `active` must stay valid until the next linearise().
  void linearise(const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<const double> mass,
                 const ActiveSet& active, SystemCoefficients coef, std::span<Eigen::Vector3d> f,
                 std::span<Eigen::Vector3d> kv, std::span<const ExternalStiffness> external = {});

  // y = A p; rows of frozen nodes are zero (p must be zero on them).
  void apply(std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y) const;

  // A assembled over the 3n dofs (node i's dofs 3i..3i+2), both triangles; a frozen node's rows
  // and columns are zero except a unit diagonal, so the matrix is SPD and decoupled there (for a
  // factor used as a preconditioner, sparse_factor.h). Its product equals apply() to round-off.
  Eigen::SparseMatrix<double> assembled() const;

  // Inverse of each 3x3 diagonal block of A (zero for fixed nodes).
  std::span<const Eigen::Matrix3d> inverse_block_diagonal() const { return inv_diag_; }

  // P^T A P for the rigid motions P of the coarse space's aggregates (coarse_space.h), from the
  // cached rows. Rows whose nodes all lie in one aggregate add nothing (the constraints are rigid
  // invariant: exactly for the Gauss-Newton rows; the small curvature part of stretched edges and
  // of stretched bindings inside an aggregate is dropped, which a preconditioner may) and are
  // skipped, as are fixed nodes.
  // Sparse: an aggregate couples with the aggregates its rows reach.
  Eigen::SparseMatrix<double> galerkin(const CoarseSpace& coarse) const;
  // One part of it into `out`, for a coarse space given by its nodes' aggregates (-1: none) and
  // rotation arms: the mass of nodes part, part + parts, ..., and the rows of each family at those
  // indices (CoarseSpace::refresh_part spreads a refresh over several solves this way).
  void add_galerkin(std::span<const int> aggregate_of, std::span<const Eigen::Vector3d> arm,
                    int part, int parts, CoarseBlocks& out) const;

  // Gershgorin row sums of W A W with W = diag(w): row_i = sum_j |A_ij| w_i w_j (block 2-norms
  // bounded by their rank-one structure), for the explicit stability bound.
  void gershgorin_rows(std::span<const double> w, std::span<double> row) const;

 private:
  struct DistanceRow {
    mesh::Index i, j;
    Eigen::Vector3d n;  // unit direction i -> j
    double alpha;       // (c_d k_d + c_k k) / L0^2: the n n^T part
    double curvature;   // c_k k C / (L L0) for stretched edges: the (I - n n^T) part
  };
  template <std::size_t N>
  struct Row {
    std::array<mesh::Index, N> nodes;
    std::array<Eigen::Vector3d, N> g;  // sqrt(c_d k_d + c_k k) grad C
  };
  // A tetrahedron's gradients sum to zero: g_0 = -(g_1 + g_2 + g_3) is not stored, which makes
  // the row 88 instead of 112 bytes (the product streams these rows).
  struct VolumeRow {
    std::array<mesh::Index, 4> nodes;
    std::array<Eigen::Vector3d, 3> g;  // scaled gradients of nodes 1..3
  };
  struct BindingRow {
    std::array<mesh::Index, 5> nodes;  // node, tet nodes
    std::array<double, 5> c;           // 1, -w_0..-w_3
    double s;                          // c_d k_d + c_k k
  };
  std::vector<DistanceRow> distance_;
  std::vector<Row<3>> area_;
  std::vector<VolumeRow> volume_;
  std::vector<BindingRow> bindings_;
  CorotationalRows corotational_;            // four elements to a pack (corotational_rows.h)
  std::vector<ExternalStiffness> external_;  // stiffness scaled by coef.stiffness
  std::vector<double> mass_;                 // coef.mass * m
  std::vector<std::uint8_t> fixed_;          // the frozen mask: fixed or asleep
  std::vector<Eigen::Matrix3d> inv_diag_;
};

}  // namespace hvss::tissue
