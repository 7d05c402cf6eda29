#pragma once
// The linear system of the linearised backward Euler step (Baraff & Witkin 1998, Eq. 6):
//   (M + h D + h^2 K) dv = h (f + h (df/dx) v) = h (f - h K v),
// applied matrix-free from the gradients cached in a Linearisation. Here K = -df/dx is the
// positive semi-definite Gauss-Newton stiffness sum_c k_c grad C_c grad C_c^T, plus the curvature
// term k C d2C of stretched edges (its PSD part; the curvature of area and volume constraints is
// indefinite and dropped), plus the exact k J^T J of bindings; D = -df/dv = sum_c k_d,c grad C_c
// grad C_c^T is exact. Fixed nodes are removed from the system: their rows and columns are zero
// (the "filter" of Baraff & Witkin, Sec. 5.3), and the caller keeps their entries of the iterate
// at zero.
//
// Matrix-free vs an assembled block-sparse matrix: per product both touch every constraint once
// (~0.3 Mflop for the kidney); matrix-free skips the assembly (which would cost more than a
// product: a tetrahedron fills 16 3x3 blocks) and needs no pattern. Measured in
// docs/PERFORMANCE_TISSUE.md.

#include <Eigen/Core>

#include <cstdint>
#include <span>

#include "server/tissue/constraint_set.h"

namespace hvss::tissue {

// A = mass M + damping D + stiffness K, e.g. {1, h, h^2} for the Euler step, {0, 0, 1} for K.
struct SystemCoefficients {
  double mass;
  double damping;
  double stiffness;
};

// y = A p. Rows of fixed nodes are set to zero.
void apply_system(const ConstraintSet& cs, const Linearisation& lin, std::span<const double> mass,
                  std::span<const std::uint8_t> fixed, SystemCoefficients coef,
                  std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y);

// Inverse of each 3x3 diagonal block of A (the block-Jacobi preconditioner); zero for fixed
// nodes.
void system_block_diagonal_inverse(const ConstraintSet& cs, const Linearisation& lin,
                                   std::span<const double> mass,
                                   std::span<const std::uint8_t> fixed, SystemCoefficients coef,
                                   std::span<Eigen::Matrix3d> inv);

}  // namespace hvss::tissue
