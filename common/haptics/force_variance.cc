#include "common/haptics/force_variance.h"

namespace hvss::haptics {

Eigen::Vector3d force_variance(std::span<const Eigen::Vector3d> forces) noexcept {
  // Eq. 2 as printed: n - 1 squared differences, divided by n.
  const std::size_t n = forces.size();
  if (n < 2) return Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i + 1 < n; ++i) sum += (forces[i + 1] - forces[i]).cwiseAbs2();
  return sum / static_cast<double>(n);
}

}  // namespace hvss::haptics
