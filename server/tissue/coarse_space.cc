#include "server/tissue/coarse_space.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "server/tissue/constraint_set.h"
#include "server/tissue/linearised_system.h"

namespace hvss::tissue {

namespace {

// Coarse spaces of up to this many dofs are factored dense: a dense triangular solve streams
// the factor at full vector width, a sparse one follows the elimination tree element by element
// (measured: dense is faster on the kidney's 240 dofs, sparse on the raptor's ~700).
constexpr int kDenseDofs = 400;

// The node graph of a constraint set, compressed rows: node i's neighbours are
// neighbour[offset[i] .. offset[i + 1]).
struct NodeGraph {
  std::vector<int> offset, neighbour;
};

NodeGraph node_graph(const ConstraintSet& cs, std::size_t n) {
  std::vector<std::pair<int, int>> pairs;
  for (const ConstraintFamily family :
       {ConstraintFamily::distance, ConstraintFamily::area, ConstraintFamily::volume,
        ConstraintFamily::binding, ConstraintFamily::corotational}) {
    const int count = static_cast<int>(cs.family_size(family));
    std::array<int, 8> nodes;
    for (int c = 0; c < count; ++c) {
      std::size_t k = 0;
      cs.for_each_node(family, c, [&](auto i) { nodes[k++] = static_cast<int>(i); });
      for (std::size_t a = 0; a < k; ++a) {
        for (std::size_t b = 0; b < k; ++b) {
          if (a != b) pairs.emplace_back(nodes[a], nodes[b]);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  NodeGraph g;
  g.offset.assign(n + 1, 0);
  for (const auto& [i, j] : pairs) ++g.offset[static_cast<std::size_t>(i) + 1];
  for (std::size_t i = 0; i < n; ++i) g.offset[i + 1] += g.offset[i];
  g.neighbour.reserve(pairs.size());
  for (const auto& pair : pairs) g.neighbour.push_back(pair.second);
  return g;
}

}  // namespace

CoarseSpace::CoarseSpace(const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
                         std::span<const std::uint8_t> fixed, int nodes_per_aggregate,
                         bool rotations)
    : per_(rotations ? 6 : 3),
      aggregate_of_(x.size(), -1),
      arm_(x.size(), Eigen::Vector3d::Zero()) {
  if (nodes_per_aggregate < 4) {
    throw std::invalid_argument("CoarseSpace: nodes_per_aggregate must be >= 4");
  }
  const std::size_t n = x.size();
  std::size_t free = 0;
  for (std::size_t i = 0; i < n; ++i) free += fixed[i] ? 0 : 1;
  if (free == 0) return;
  const NodeGraph graph = node_graph(cs, n);

  // Farthest-point seeds in hop distance, each new seed relaxing the distances around it (a
  // breadth-first search that stops where the old seeds are nearer): the cells of the seeds are
  // a graph-Voronoi partition. Unreached nodes (another connected part) are the farthest.
  constexpr int kUnreached = std::numeric_limits<int>::max();
  const std::size_t wanted = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(static_cast<double>(free) / nodes_per_aggregate)));
  std::vector<int> distance(n, kUnreached), owner(n, -1);
  std::vector<int> queue;
  int seeds = 0;
  for (;;) {
    int far = -1;
    for (std::size_t i = 0; i < n; ++i) {
      if (!fixed[i] && (far < 0 || distance[i] > distance[static_cast<std::size_t>(far)]))
        far = static_cast<int>(i);
    }
    if (distance[static_cast<std::size_t>(far)] == 0) break;  // every free node is a seed
    if (static_cast<std::size_t>(seeds) >= wanted &&
        distance[static_cast<std::size_t>(far)] != kUnreached)
      break;
    distance[static_cast<std::size_t>(far)] = 0;
    owner[static_cast<std::size_t>(far)] = seeds;
    queue.assign(1, far);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const auto i = static_cast<std::size_t>(queue[head]);
      for (int k = graph.offset[i]; k < graph.offset[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(graph.neighbour[static_cast<std::size_t>(k)]);
        if (fixed[j] || distance[j] <= distance[i] + 1) continue;
        distance[j] = distance[i] + 1;
        owner[j] = seeds;
        queue.push_back(static_cast<int>(j));
      }
    }
    ++seeds;
  }

  // Cells of fewer than 4 nodes (near-singular rotation blocks) join a neighbouring cell of 4 or
  // more, passes until none is left that touches one.
  std::vector<int> size(static_cast<std::size_t>(seeds), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (owner[i] >= 0) ++size[static_cast<std::size_t>(owner[i])];
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const int from = owner[i];
      if (from < 0 || size[static_cast<std::size_t>(from)] >= 4) continue;
      for (int k = graph.offset[i]; k < graph.offset[i + 1]; ++k) {
        const int to =
            owner[static_cast<std::size_t>(graph.neighbour[static_cast<std::size_t>(k)])];
        if (to < 0 || to == from) continue;
        for (int& o : owner) {
          if (o == from) o = to;
        }
        size[static_cast<std::size_t>(to)] += size[static_cast<std::size_t>(from)];
        size[static_cast<std::size_t>(from)] = 0;
        changed = true;
        break;
      }
    }
  }
  std::vector<std::vector<int>> groups, small;
  {
    std::vector<std::vector<int>> members(static_cast<std::size_t>(seeds));
    for (std::size_t i = 0; i < n; ++i) {
      if (owner[i] >= 0) members[static_cast<std::size_t>(owner[i])].push_back(static_cast<int>(i));
    }
    for (auto& m : members) {
      if (!m.empty()) (m.size() >= 4 ? groups : small).push_back(std::move(m));
    }
  }
  // A part of fewer than 4 free nodes in all: to the aggregate with the nearest centroid.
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
  // members_ by aggregate (a counting sort), so that add_correction sums an aggregate's rows in
  // registers and stores its coarse entries once.
  member_offset_.assign(static_cast<std::size_t>(aggregates_) + 1, 0);
  for (std::size_t i = 0; i < base_aggregate_.size(); ++i) {
    const int g = base_aggregate_[i];
    const bool in = g >= 0 && !frozen_[i] && in_coarse_[static_cast<std::size_t>(g)];
    aggregate_of_[i] = in ? g : -1;
    if (in) ++member_offset_[static_cast<std::size_t>(g) + 1];
  }
  for (int g = 0; g < aggregates_; ++g) {
    member_offset_[static_cast<std::size_t>(g) + 1] += member_offset_[static_cast<std::size_t>(g)];
  }
  members_.resize(static_cast<std::size_t>(member_offset_.back()));
  std::vector<int> next(member_offset_.begin(), member_offset_.end() - 1);
  for (std::size_t i = 0; i < aggregate_of_.size(); ++i) {
    const int g = aggregate_of_[i];
    if (g >= 0)
      members_[static_cast<std::size_t>(next[static_cast<std::size_t>(g)]++)] = static_cast<int>(i);
  }
}

void CoarseSpace::mask(std::span<const std::uint8_t> frozen) {
  frozen_.assign(frozen.begin(), frozen.end());
  apply_mask();
}

bool CoarseSpace::refresh(const LinearisedSystem& a, std::span<const Eigen::Vector3d> x) {
  begin_refresh(x);
  refresh_part(a, 0, 1);
  return finish_refresh();
}

void CoarseSpace::begin_refresh(std::span<const Eigen::Vector3d> x) {
  const std::size_t n = base_aggregate_.size();
  // Aggregates with at least 4 unmasked nodes (3 non-collinear ones fix a rigid motion).
  std::vector<int> awake(static_cast<std::size_t>(aggregates_), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (base_aggregate_[i] >= 0 && !frozen_[i])
      ++awake[static_cast<std::size_t>(base_aggregate_[i])];
  }
  pending_in_coarse_.resize(static_cast<std::size_t>(aggregates_));
  for (int g = 0; g < aggregates_; ++g) pending_in_coarse_[g] = awake[g] >= 4 ? 1 : 0;
  pending_aggregate_of_.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int g = base_aggregate_[i];
    if (g >= 0 && !frozen_[i] && pending_in_coarse_[static_cast<std::size_t>(g)])
      pending_aggregate_of_[i] = g;
  }
  // Rotation arms about each aggregate's current centroid, for every node of the aggregation
  // (a node the mask lets in later uses the same arms in P and P^T, so B stays symmetric).
  std::vector<Eigen::Vector3d> centre(aggregates_, Eigen::Vector3d::Zero());
  std::vector<int> count(aggregates_, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (base_aggregate_[i] < 0) continue;
    centre[base_aggregate_[i]] += x[i];
    ++count[base_aggregate_[i]];
  }
  for (int g = 0; g < aggregates_; ++g) centre[g] /= std::max(1, count[g]);
  pending_arm_.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    if (base_aggregate_[i] >= 0) pending_arm_[i] = x[i] - centre[base_aggregate_[i]];
  }
  pending_ = std::make_unique<CoarseBlocks>(aggregates_);
}

void CoarseSpace::refresh_part(const LinearisedSystem& a, int part, int parts) {
  if (pending_) a.add_galerkin(pending_aggregate_of_, pending_arm_, part, parts, *pending_);
}

bool CoarseSpace::finish_refresh() {
  if (!pending_) return false;
  const std::unique_ptr<CoarseBlocks> blocks = std::move(pending_);
  Eigen::SparseMatrix<double> ac = blocks->matrix(per_);
  // A left-out aggregate's block is the identity (its rows are zero otherwise): decoupled.
  for (int g = 0; g < aggregates_; ++g) {
    if (pending_in_coarse_[g]) continue;
    for (int d = 0; d < per_; ++d) ac.coeffRef(per_ * g + d, per_ * g + d) = 1;
  }
  if (dofs() <= kDenseDofs) {
    Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(ac)};
    if (llt.info() != Eigen::Success) return false;
    dense_ = std::move(llt);
    sparse_.reset();
  } else {
    ac.makeCompressed();
    auto factor = std::make_unique<CoarseFactor>(ac);
    if (factor->info() != Eigen::Success) return false;
    sparse_ = std::move(factor);
  }
  // The new P: its aggregates and arms, with the mask as it is now (it may have changed since
  // begin_refresh: a masked P keeps B SPD, see the header).
  in_coarse_ = pending_in_coarse_;
  arm_.swap(pending_arm_);
  apply_mask();
  ready_ = true;
  return true;
}

void CoarseSpace::add_correction(std::span<const Eigen::Vector3d> r,
                                 std::span<Eigen::Vector3d> z) const {
  if (!ready_) return;
  for (int g = 0; g < aggregates_; ++g) {
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
    for (int k = member_offset_[static_cast<std::size_t>(g)];
         k < member_offset_[static_cast<std::size_t>(g) + 1]; ++k) {
      const auto i = static_cast<std::size_t>(members_[static_cast<std::size_t>(k)]);
      t += r[i];
      if (per_ == 6) w += arm_[i].cross(r[i]);
    }
    rc_.segment<3>(per_ * g) = t;
    if (per_ == 6) rc_.segment<3>(per_ * g + 3) = w;
  }
  if (sparse_) {
    yc_ = sparse_->solve(rc_);
  } else {
    yc_ = rc_;
    dense_.solveInPlace(yc_);
  }
  for (int g = 0; g < aggregates_; ++g) {
    const Eigen::Vector3d t = yc_.segment<3>(per_ * g);
    const Eigen::Vector3d w =
        per_ == 6 ? Eigen::Vector3d(yc_.segment<3>(per_ * g + 3)) : Eigen::Vector3d::Zero();
    for (int k = member_offset_[static_cast<std::size_t>(g)];
         k < member_offset_[static_cast<std::size_t>(g) + 1]; ++k) {
      const auto i = static_cast<std::size_t>(members_[static_cast<std::size_t>(k)]);
      z[i] += t + w.cross(arm_[i]);
    }
  }
}

}  // namespace hvss::tissue
