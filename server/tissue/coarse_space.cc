#include "server/tissue/coarse_space.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

#include "server/tissue/linearised_system.h"

namespace hvss::tissue {

CoarseSpace::CoarseSpace(std::span<const Eigen::Vector3d> x, std::span<const std::uint8_t> fixed,
                         int nodes_per_aggregate, bool rotations)
    : per_(rotations ? 6 : 3),
      aggregate_of_(x.size(), -1),
      arm_(x.size(), Eigen::Vector3d::Zero()) {
  if (nodes_per_aggregate < 4) {
    throw std::invalid_argument("CoarseSpace: nodes_per_aggregate must be >= 4");
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  std::size_t free = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (fixed[i]) continue;
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
    ++free;
  }
  if (free == 0) return;
  // Cell edge so that the bounding box holds about free / nodes_per_aggregate cells; the organ
  // fills only part of its box, so cells are counted again below and the edge is not critical.
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-12);
  const double cells = std::max(1.0, static_cast<double>(free) / nodes_per_aggregate);
  double h = std::cbrt(extent.prod() / cells);
  std::map<std::array<long, 3>, std::vector<int>> grid;
  auto cell_of = [&](const Eigen::Vector3d& p, double edge) {
    return std::array<long, 3>{static_cast<long>(std::floor((p.x() - lo.x()) / edge)),
                               static_cast<long>(std::floor((p.y() - lo.y()) / edge)),
                               static_cast<long>(std::floor((p.z() - lo.z()) / edge))};
  };
  // Grow the cell until the occupied cells average the requested size (the box is mostly empty
  // for a curved organ); a few passes at most.
  for (int pass = 0; pass < 8; ++pass) {
    grid.clear();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!fixed[i]) grid[cell_of(x[i], h)].push_back(static_cast<int>(i));
    }
    if (static_cast<double>(free) / static_cast<double>(grid.size()) >= 0.7 * nodes_per_aggregate) {
      break;
    }
    h *= 1.15;
  }
  // Small cells (a sliver of the organ in a corner cell) make near-singular rotation blocks:
  // merge each into the nearest big cell.
  std::vector<std::vector<int>> groups;
  std::vector<std::vector<int>> small;
  for (auto& [key, nodes] : grid) (nodes.size() >= 4 ? groups : small).push_back(nodes);
  if (groups.empty()) {
    groups.emplace_back();
    for (auto& s : small) groups[0].insert(groups[0].end(), s.begin(), s.end());
    small.clear();
  }
  std::vector<Eigen::Vector3d> centre(groups.size(), Eigen::Vector3d::Zero());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (int i : groups[g]) centre[g] += x[i];
    centre[g] /= static_cast<double>(groups[g].size());
  }
  for (const auto& s : small) {
    for (int i : s) {
      std::size_t best = 0;
      for (std::size_t g = 1; g < groups.size(); ++g) {
        if ((x[i] - centre[g]).squaredNorm() < (x[i] - centre[best]).squaredNorm()) best = g;
      }
      groups[best].push_back(i);
    }
  }
  aggregates_ = static_cast<int>(groups.size());
  for (int g = 0; g < aggregates_; ++g) {
    for (int i : groups[g]) aggregate_of_[i] = g;
  }
  base_aggregate_ = aggregate_of_;
  frozen_.assign(fixed.begin(), fixed.end());
  in_coarse_.assign(static_cast<std::size_t>(aggregates_), 1);
  apply_mask();
  rc_.resize(dofs());
  yc_.resize(dofs());
}

void CoarseSpace::apply_mask() {
  members_.clear();
  for (std::size_t i = 0; i < base_aggregate_.size(); ++i) {
    const int g = base_aggregate_[i];
    const bool in = g >= 0 && !frozen_[i] && in_coarse_[static_cast<std::size_t>(g)];
    aggregate_of_[i] = in ? g : -1;
    if (in) members_.push_back(static_cast<int>(i));
  }
}

void CoarseSpace::mask(std::span<const std::uint8_t> frozen) {
  frozen_.assign(frozen.begin(), frozen.end());
  apply_mask();
}

bool CoarseSpace::refresh(const LinearisedSystem& a, std::span<const Eigen::Vector3d> x) {
  // Aggregates with at least 4 unmasked nodes (3 non-collinear ones fix a rigid motion).
  std::vector<int> awake(static_cast<std::size_t>(aggregates_), 0);
  for (std::size_t i = 0; i < base_aggregate_.size(); ++i) {
    if (base_aggregate_[i] >= 0 && !frozen_[i])
      ++awake[static_cast<std::size_t>(base_aggregate_[i])];
  }
  for (int g = 0; g < aggregates_; ++g) in_coarse_[g] = awake[g] >= 4 ? 1 : 0;
  apply_mask();
  // Rotation arms about each aggregate's current centroid, for every node of the aggregation
  // (a node the mask lets in later uses the same arms in P and P^T, so B stays symmetric).
  std::vector<Eigen::Vector3d> centre(aggregates_, Eigen::Vector3d::Zero());
  std::vector<int> count(aggregates_, 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (base_aggregate_[i] < 0) continue;
    centre[base_aggregate_[i]] += x[i];
    ++count[base_aggregate_[i]];
  }
  for (int g = 0; g < aggregates_; ++g) centre[g] /= std::max(1, count[g]);
  for (std::size_t i = 0; i < x.size(); ++i) {
    arm_[i].setZero();
    if (base_aggregate_[i] >= 0) arm_[i] = x[i] - centre[base_aggregate_[i]];
  }
  Eigen::MatrixXd ac = a.galerkin(*this);
  for (int g = 0; g < aggregates_; ++g) {
    if (!in_coarse_[g]) ac.block(per_ * g, per_ * g, per_, per_).setIdentity();
  }
  Eigen::LLT<Eigen::MatrixXd> llt(ac);
  if (llt.info() != Eigen::Success) return false;
  factor_ = std::move(llt);
  ready_ = true;
  return true;
}

void CoarseSpace::add_correction(std::span<const Eigen::Vector3d> r,
                                 std::span<Eigen::Vector3d> z) const {
  if (!ready_) return;
  rc_.setZero();
  for (const int i : members_) {
    const int g = aggregate_of_[i];
    rc_.segment<3>(per_ * g) += r[i];
    if (per_ == 6) rc_.segment<3>(per_ * g + 3) += arm_[i].cross(r[i]);
  }
  yc_ = rc_;
  factor_.solveInPlace(yc_);
  for (const int i : members_) {
    const int g = aggregate_of_[i];
    z[i] += yc_.segment<3>(per_ * g);
    if (per_ == 6) z[i] += Eigen::Vector3d(yc_.segment<3>(per_ * g + 3)).cross(arm_[i]);
  }
}

}  // namespace hvss::tissue
