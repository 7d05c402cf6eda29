#pragma once
// The coarse level of a two-level additive Schwarz preconditioner for the Euler system
// A = M + h D + h^2 K (linearised_system.h):
//   z = B^-1 r + P (P^T A P)^-1 P^T r,     B = block diagonal of A (block-Jacobi),
// with P the rigid motions of aggregates of the free nodes (Toselli & Widlund, "Domain
// Decomposition Methods", 2005, Ch. 2 and 3; the rigid-body coarse space of smoothed-aggregation
// multigrid, Vanek, Mandel & Brezina 1996, without the smoothing). Block-Jacobi only removes
// error that is local to a node; the error left after a contact appears or moves is smooth
// over the whole organ (the kidney bends as a body), and CG needs tens of iterations to carry it
// across the mesh one node layer per product. The coarse solve removes it in one step.
//
// The aggregates are grown on the mesh graph (nodes sharing a constraint), not cut from space:
// graph-Voronoi cells of farthest-point seeds, each connected and of about the requested size.
// Cells of a spatial grid sized from the bounding box fail on slender shapes: the box is mostly
// empty, so the cells come out few and large, and one cell joins parts that only lie close (a
// jaw and a hand, a leg and the tail), whose common rigid motion the body does not have. On
// SOFA's raptor, grid cells leave block-Jacobi's 68-71 CG iterations per step in contact;
// connected cells leave about a third of that (docs/PERFORMANCE.md, "Coarse space").
//
// An aggregate has 3 translation dofs, or 6 with rotations about its centroid (the Teschner
// constraints are invariant under rigid motions, so a constraint inside one aggregate adds nothing
// to P^T K P: only the coupling between aggregates and the mass do). The coarse matrix is sparse
// (an aggregate couples with its neighbours only) and factored by Cholesky, dense when small and
// sparse (AMD ordering) when not; it is refreshed every few steps
// (ImplicitSolverOptions::coarse_refresh_steps) because any SPD preconditioner keeps PCG exact:
// a lagged one only costs iterations, never accuracy.
//
// Region sleeping (active_region.h) makes asleep nodes Dirichlet nodes of the solve. mask() takes
// them out of the prolongation P (their rows zero) without refactoring: B^-1 = D^-1 + P_m C^-1
// P_m^T stays SPD on the awake nodes for any SPD C, so a coarse matrix built for another active
// set only costs iterations. refresh() builds C for the current mask; an aggregate with fewer
// than 4 awake nodes (its rotation block would be singular) is left out until the next refresh
// (its nodes get block-Jacobi only, its coarse block is the identity, decoupled).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace hvss::tissue {

class LinearisedSystem;
struct ConstraintSet;

// P^T A P as 6x6 blocks of the aggregate pairs (s, t), s <= t, that couple (a 3-dof coarse space
// uses their top-left 3x3); matrix() mirrors them (of a diagonal block it reads the upper
// triangle). A table of aggregates^2 slots finds a pair's block in one lookup.
class CoarseBlocks {
 public:
  using Block = Eigen::Matrix<double, 6, 6>;
  explicit CoarseBlocks(int aggregates)
      : n_(static_cast<std::size_t>(aggregates)), slot_(n_ * n_, -1) {}
  Block& at(int s, int t) {
    int& k = slot_[static_cast<std::size_t>(s) * n_ + static_cast<std::size_t>(t)];
    if (k < 0) {
      k = static_cast<int>(blocks_.size());
      blocks_.emplace_back(Block::Zero());
      pairs_.emplace_back(s, t);
    }
    return blocks_[static_cast<std::size_t>(k)];
  }
  Eigen::SparseMatrix<double> matrix(int per) const {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(2 * blocks_.size() * static_cast<std::size_t>(per * per));
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
      const auto [s, u] = pairs_[k];
      const Block& b = blocks_[k];
      for (int r = 0; r < per; ++r) {
        for (int c = 0; c < per; ++c) {
          if (s != u) {
            t.emplace_back(per * s + r, per * u + c, b(r, c));
            t.emplace_back(per * u + c, per * s + r, b(r, c));
          } else if (r <= c) {
            t.emplace_back(per * s + r, per * s + c, b(r, c));
            if (r != c) t.emplace_back(per * s + c, per * s + r, b(r, c));
          }
        }
      }
    }
    const auto dofs = static_cast<Eigen::Index>(static_cast<std::size_t>(per) * n_);
    Eigen::SparseMatrix<double> out(dofs, dofs);
    out.setFromTriplets(t.begin(), t.end());
    return out;
  }

 private:
  std::size_t n_;
  std::vector<int> slot_;
  std::vector<Block, Eigen::aligned_allocator<Block>> blocks_;
  std::vector<std::pair<int, int>> pairs_;
};

class CoarseSpace {
 public:
  // Groups the free nodes into connected aggregates of about `nodes_per_aggregate` nodes on the
  // graph of `cs` (nodes sharing a constraint or a binding): free / nodes_per_aggregate seeds by
  // farthest-point sampling of hop distance, each free node to its nearest seed (every connected
  // part of the free nodes gets a seed of its own); an aggregate with fewer than 4 nodes joins a
  // neighbouring one (or, alone in its part, the one with the nearest centroid, at positions x).
  CoarseSpace(const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
              std::span<const std::uint8_t> fixed, int nodes_per_aggregate, bool rotations);

  int aggregate_count() const { return aggregates_; }
  int dofs() const { return aggregates_ * per_; }

  // P^T A P of the system as linearised now, with rotation arms from positions x; factors it.
  // Returns false (and keeps the previous factor) if the coarse matrix is not positive definite.
  bool refresh(const LinearisedSystem& a, std::span<const Eigen::Vector3d> x);
  bool ready() const { return ready_; }
  // The same spread over solves: begin_refresh fixes the new P (the current mask, arms from x),
  // each refresh_part adds a part of the system linearised then (LinearisedSystem::add_galerkin),
  // finish_refresh factors the sum and puts it and its P in use. Its parts come from different
  // steps' systems: each is PSD, the mass makes the sum SPD, so it is a valid coarse matrix (of a
  // system between those steps'); until it is finished the previous one stays in use.
  void begin_refresh(std::span<const Eigen::Vector3d> x);
  void refresh_part(const LinearisedSystem& a, int part, int parts);
  bool finish_refresh();
  bool refreshing() const { return pending_ != nullptr; }

  // Takes the nodes with frozen[i] != 0 (fixed or asleep) out of P; keeps the factor.
  void mask(std::span<const std::uint8_t> frozen);

  // z += P (P^T A P)^-1 P^T r.
  void add_correction(std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z) const;

  // Node i's aggregate (-1 for fixed, masked and left-out nodes) and its arm x_i - centroid at
  // the last refresh.
  std::span<const int> aggregate_of() const { return aggregate_of_; }
  std::span<const Eigen::Vector3d> arms() const { return arm_; }
  int per_aggregate() const { return per_; }

 private:
  int aggregates_ = 0;
  int per_ = 3;
  void apply_mask();
  std::vector<int> base_aggregate_;  // the aggregation of the free nodes, fixed at construction
  std::vector<std::uint8_t> frozen_;
  std::vector<std::uint8_t> in_coarse_;  // per aggregate, at the last refresh
  std::vector<int> aggregate_of_;
  // Nodes with aggregate_of_ >= 0, by aggregate: aggregate g's are
  // members_[member_offset_[g] .. member_offset_[g + 1]).
  std::vector<int> members_, member_offset_;
  std::vector<Eigen::Vector3d> arm_;
  // The refresh under way: its blocks, and the P they are for (in_coarse_, aggregate_of_ and arm_
  // once it is finished).
  std::unique_ptr<CoarseBlocks> pending_;
  std::vector<std::uint8_t> pending_in_coarse_;
  std::vector<int> pending_aggregate_of_;
  std::vector<Eigen::Vector3d> pending_arm_;
  using CoarseFactor =
      Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>>;
  Eigen::LLT<Eigen::MatrixXd> dense_;
  std::unique_ptr<CoarseFactor> sparse_;
  bool ready_ = false;
  mutable Eigen::VectorXd rc_, yc_;  // scratch of add_correction (no allocation per call)
};

}  // namespace hvss::tissue
