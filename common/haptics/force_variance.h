#pragma once
// The force-quality metric of the paper (Eq. 2, Table III), per axis:
//   v = sum_{i=1}^{n-1} (f_{i+1} - f_i)^2 / n
// Despite its name in the paper it is not the variance of the values but the mean squared
// sample-to-sample difference (a roughness measure; note the division by n, not n - 1): a
// constant force gives 0 whatever its size, a step of height h gives h^2/n, and the same step
// ramped over S ticks by the smoother gives S*(h/S)^2/n = h^2/(S*n), S times less.
// It depends on the sampling rate and on the scale of the force, so Table III's "after smoothing"
// column also contains the map step's scale-down (docs/PAPER.md): compute it for map alone and for
// map + smooth to see what each step does.
//
// n < 2 gives 0. Non-finite samples propagate (it is a diagnostic, not a device signal).

#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace hvss::haptics {

// Batch Eq. 2 over a recorded force sequence.
Eigen::Vector3d force_variance(std::span<const Eigen::Vector3d> forces) noexcept;

// Online Eq. 2 with O(1) storage (previous sample, running sum, count); value() after the same
// samples equals force_variance() of the sequence (same summation order, bit for bit). Cheap
// enough to run in the servo loop.
class ForceVarianceAccumulator {
 public:
  void add(const Eigen::Vector3d& f) noexcept {
    if (count_ > 0) sum_ += (f - previous_).cwiseAbs2();
    previous_ = f;
    ++count_;
  }
  // Eq. 2 over the samples so far (0 for fewer than two).
  Eigen::Vector3d value() const noexcept {
    return count_ < 2 ? Eigen::Vector3d::Zero()
                      : Eigen::Vector3d(sum_ / static_cast<double>(count_));
  }
  std::size_t count() const noexcept { return count_; }
  void reset() noexcept { *this = ForceVarianceAccumulator{}; }

 private:
  Eigen::Vector3d previous_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  std::size_t count_ = 0;
};

}  // namespace hvss::haptics
