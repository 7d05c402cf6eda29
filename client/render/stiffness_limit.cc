#include "client/render/stiffness_limit.h"

#include <Eigen/Eigenvalues>

#include <cmath>

namespace hvss::render {

double stiffness_fraction(const LocalContactModel& model,
                          const Eigen::Vector3d& max_stiffness_n_per_m) noexcept {
  if (!model.valid || !is_finite(model) || !max_stiffness_n_per_m.allFinite() ||
      (max_stiffness_n_per_m.array() <= 0).any())
    return 0;
  const Eigen::Matrix3d s = -model.K();
  const Eigen::Vector3d inv_root = max_stiffness_n_per_m.cwiseSqrt().cwiseInverse();
  // Whitened by the limits: "within the limits" is every eigenvalue <= 1.
  const Eigen::Matrix3d m =
      inv_root.asDiagonal() * (0.5 * (s + s.transpose())) * inv_root.asDiagonal();
  const double largest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m, Eigen::EigenvaluesOnly)
                             .eigenvalues()
                             .maxCoeff();
  return std::isfinite(largest) ? std::max(0.0, largest) : 0.0;
}

LocalContactModel limit_stiffness(const LocalContactModel& model, double gain,
                                  const Eigen::Vector3d& max_stiffness_n_per_m) noexcept {
  if (!std::isfinite(gain) || gain <= 0) return model;
  const double fraction = gain * stiffness_fraction(model, max_stiffness_n_per_m);
  if (!(fraction > 1)) return model;
  LocalContactModel out = model;
  for (double& k : out.stiffness) k /= fraction;
  return out;
}

}  // namespace hvss::render
