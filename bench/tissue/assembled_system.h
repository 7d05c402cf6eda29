#pragma once
// Benchmark-only alternative to the matrix-free system product (server/tissue/system_operator.h):
// the same matrix A = c_m M + c_d D + c_k K assembled into a 3x3 block-sparse (BSR) matrix with a
// fixed pattern built once from the topology, so the choice between the two can be measured.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <span>
#include <vector>

#include "server/tissue/linearised_system.h"
#include "server/tissue/model_builder.h"

namespace hvss::tissue::bench {

class AssembledSystem {
 public:
  explicit AssembledSystem(const BuiltModel& b) : n_(static_cast<int>(b.state.position.size())) {
    const ConstraintSet& cs = b.constraints;
    std::vector<std::vector<int>> nb(n_);
    for (int i = 0; i < n_; ++i) nb[i].push_back(i);
    auto connect = [&](std::span<const mesh::Index> nodes) {
      for (mesh::Index a : nodes)
        for (mesh::Index c : nodes) nb[a].push_back(c);
    };
    for (const auto& c : cs.distance) connect(c.nodes);
    for (const auto& c : cs.area) connect(c.nodes);
    for (const auto& c : cs.volume) connect(c.nodes);
    for (const auto& c : cs.bindings) {
      const mesh::Index nodes[5] = {c.node, c.tet[0], c.tet[1], c.tet[2], c.tet[3]};
      connect(nodes);
    }
    row_.push_back(0);
    for (auto& r : nb) {
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
      col_.insert(col_.end(), r.begin(), r.end());
      row_.push_back(static_cast<int>(col_.size()));
    }
    val_.resize(col_.size());
    auto slots = [&](std::span<const mesh::Index> nodes, std::vector<int>& out) {
      for (mesh::Index a : nodes)
        for (mesh::Index c : nodes) out.push_back(slot(a, c));
    };
    for (const auto& c : cs.distance) slots(c.nodes, distance_slots_);
    for (const auto& c : cs.area) slots(c.nodes, area_slots_);
    for (const auto& c : cs.volume) slots(c.nodes, volume_slots_);
    for (const auto& c : cs.bindings) {
      const mesh::Index nodes[5] = {c.node, c.tet[0], c.tet[1], c.tet[2], c.tet[3]};
      slots(nodes, binding_slots_);
    }
  }

  std::size_t block_count() const { return col_.size(); }

  // Evaluates every constraint's gradient at x and accumulates A (no forces).
  void assemble(const BuiltModel& b, std::span<const Eigen::Vector3d> x, SystemCoefficients coef) {
    std::fill(val_.begin(), val_.end(), Eigen::Matrix3d::Zero());
    for (int i = 0; i < n_; ++i) {
      val_[slot(i, i)] = (coef.mass * b.state.mass[i]) * Eigen::Matrix3d::Identity();
    }
    const ConstraintSet& cs = b.constraints;
    std::array<Eigen::Vector3d, 2> g2;
    for (std::size_t c = 0; c < cs.distance.size(); ++c) {
      const auto& k = cs.distance[c];
      const double value = k.evaluate(x, g2);
      const Eigen::Vector3d& g = g2[1];
      Eigen::Matrix3d blk =
          (coef.damping * k.damping + coef.stiffness * k.stiffness) * g * g.transpose();
      const double curv = coef.stiffness * k.stretched_curvature(value);
      if (curv != 0) {
        blk += curv * (Eigen::Matrix3d::Identity() - (k.rest * k.rest) * g * g.transpose());
      }
      const int* s = &distance_slots_[4 * c];
      val_[s[0]] += blk;
      val_[s[1]] -= blk;
      val_[s[2]] -= blk;
      val_[s[3]] += blk;
    }
    family(cs.area, x, area_slots_, coef);
    family(cs.volume, x, volume_slots_, coef);
    for (std::size_t c = 0; c < cs.bindings.size(); ++c) {
      const auto& k = cs.bindings[c];
      const double s = coef.damping * k.damping + coef.stiffness * k.stiffness;
      const double w[5] = {1, -k.weights[0], -k.weights[1], -k.weights[2], -k.weights[3]};
      for (int a = 0; a < 5; ++a)
        for (int d = 0; d < 5; ++d)
          val_[binding_slots_[25 * c + 5 * a + d]].diagonal().array() += s * w[a] * w[d];
    }
    for (int i = 0; i < n_; ++i) {
      if (b.state.fixed[i]) {
        for (int k = row_[i]; k < row_[i + 1]; ++k) val_[k].setZero();
      }
    }
  }

  void multiply(std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y) const {
    for (int i = 0; i < n_; ++i) {
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      for (int k = row_[i]; k < row_[i + 1]; ++k) acc.noalias() += val_[k] * p[col_[k]];
      y[i] = acc;
    }
  }

 private:
  int slot(int i, int j) const {
    const auto begin = col_.begin() + row_[i], end = col_.begin() + row_[i + 1];
    return static_cast<int>(std::lower_bound(begin, end, j) - col_.begin());
  }
  template <class C, std::size_t N = C::kNodes>
  void family(const std::vector<C>& cs, std::span<const Eigen::Vector3d> x,
              const std::vector<int>& slots, SystemCoefficients coef) {
    std::array<Eigen::Vector3d, N> g;
    for (std::size_t c = 0; c < cs.size(); ++c) {
      cs[c].evaluate(x, g);
      const double s = coef.damping * cs[c].damping + coef.stiffness * cs[c].stiffness;
      for (std::size_t a = 0; a < N; ++a) {
        const Eigen::Vector3d ga = s * g[a];
        for (std::size_t d = 0; d < N; ++d) {
          val_[slots[N * N * c + N * a + d]].noalias() += ga * g[d].transpose();
        }
      }
    }
  }

  int n_;
  std::vector<int> row_, col_;
  std::vector<Eigen::Matrix3d> val_;
  std::vector<int> distance_slots_, area_slots_, volume_slots_, binding_slots_;
};

}  // namespace hvss::tissue::bench
