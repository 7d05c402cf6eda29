#pragma once
// A check shared by the tissue tests: the linearised system's block-Jacobi preconditioner is the
// inverse of A's diagonal blocks.

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdint>
#include <span>
#include <vector>

#include "server/tissue/linearised_system.h"

namespace hvss::tissue::testing {

// For every stride-th node i: inverse_block_diagonal()[i] inverts A's block (i, i), read as
// A e_(i,d) restricted to node i; zero for fixed nodes.
inline void expect_inverse_block_diagonal(const LinearisedSystem& sys,
                                          std::span<const std::uint8_t> fixed,
                                          std::size_t stride = 1) {
  const std::size_t n = fixed.size();
  for (std::size_t i = 0; i < n; i += stride) {
    if (fixed[i]) {
      EXPECT_TRUE(sys.inverse_block_diagonal()[i].isZero()) << "node " << i;
      continue;
    }
    Eigen::Matrix3d block;
    for (int d = 0; d < 3; ++d) {
      std::vector<Eigen::Vector3d> unit(n, Eigen::Vector3d::Zero()), column(n);
      unit[i][d] = 1;
      sys.apply(unit, column);
      block.col(d) = column[i];
    }
    EXPECT_LE((block * sys.inverse_block_diagonal()[i] - Eigen::Matrix3d::Identity()).norm(), 1e-9)
        << "node " << i;
  }
}

}  // namespace hvss::tissue::testing
