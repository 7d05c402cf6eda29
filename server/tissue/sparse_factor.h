#pragma once
// A sparse Cholesky factor of the Euler system A = M + h D + h^2 K (linearised_system.h), used as
// the preconditioner of CG on later steps' systems (a lagged preconditioner: any SPD B keeps PCG
// exact, a stale one only costs iterations). With the scenes' damping and step, A ~ (h d + h^2) K
// >> M is a nearly static, nearly incompressible elasticity solve that changes with the element
// rotations only, so one step's factor is a near-exact inverse of the next ones'. Simplicial LL^T
// with approximate minimum degree ordering (Amestoy, Davis & Duff 1996; Eigen's SimplicialLLT +
// AMDOrdering); the symbolic analysis is kept while the sparsity pattern (the active set) stays.
//
// Frozen nodes (fixed, asleep) have a unit diagonal in the factored matrix; apply() zeroes the
// output on the nodes frozen now, z = Z A_f^-1 Z r (Z the projection on the awake nodes), which
// is SPD on the awake subspace whatever mask the factor was built for.
//
// Nearly no CG iterations remain, but an apply and the refactorisations cost more than the
// two-level preconditioner saves on the kidney: an option, not the default (docs/PERFORMANCE.md).

#include <Eigen/Core>
#include <Eigen/SparseCholesky>

#include <cstdint>
#include <span>
#include <vector>

namespace hvss::tissue {

class LinearisedSystem;

class SparseFactor {
 public:
  // Assembles and factors A as linearised now. Returns false (keeping the previous factor) if it
  // is not positive definite.
  bool refresh(const LinearisedSystem& a);
  bool ready() const { return ready_; }

  // z = A_f^-1 r, zero on the nodes with frozen[i] != 0 (r must be zero there).
  void apply(std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z,
             std::span<const std::uint8_t> frozen) const;

  // Non-zeros of the factor L (for benches: the cost of one apply() streams L twice).
  long factor_nonzeros() const;

 private:
  using Matrix = Eigen::SparseMatrix<double>;
  Eigen::SimplicialLLT<Matrix, Eigen::Lower, Eigen::AMDOrdering<int>> llt_;
  std::vector<int> pattern_;  // outer index + inner indices of the last analysed matrix
  bool ready_ = false;
};

}  // namespace hvss::tissue
