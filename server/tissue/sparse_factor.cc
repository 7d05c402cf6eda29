#include "server/tissue/sparse_factor.h"

#include "server/tissue/linearised_system.h"

namespace hvss::tissue {

bool SparseFactor::refresh(const LinearisedSystem& a) {
  Matrix m = a.assembled();
  m.makeCompressed();
  std::vector<int> pattern(m.outerIndexPtr(), m.outerIndexPtr() + m.outerSize() + 1);
  pattern.insert(pattern.end(), m.innerIndexPtr(), m.innerIndexPtr() + m.nonZeros());
  // The symbolic analysis (AMD ordering, elimination tree) is redone only for a new pattern.
  if (!ready_ || pattern != pattern_) {
    llt_.analyzePattern(m);
    pattern_ = std::move(pattern);
  }
  llt_.factorize(m);
  if (llt_.info() != Eigen::Success) {
    ready_ = false;
    pattern_.clear();
    return false;
  }
  ready_ = true;
  return true;
}

void SparseFactor::apply(std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z,
                         std::span<const std::uint8_t> frozen) const {
  const auto dofs = static_cast<Eigen::Index>(3 * r.size());
  const Eigen::Map<const Eigen::VectorXd> rv(r.data()->data(), dofs);
  Eigen::Map<Eigen::VectorXd> zv(z.data()->data(), dofs);
  zv = llt_.solve(rv);
  for (std::size_t i = 0; i < frozen.size(); ++i) {
    if (frozen[i]) z[i].setZero();
  }
}

long SparseFactor::factor_nonzeros() const {
  return ready_ ? static_cast<long>(llt_.matrixL().nestedExpression().nonZeros()) : 0;
}

}  // namespace hvss::tissue
