#include "server/tissue/active_region.h"

#include <algorithm>

namespace hvss::tissue {
namespace {

constexpr std::array<ConstraintFamily, kConstraintFamilies> kFamilies{
    ConstraintFamily::distance, ConstraintFamily::area, ConstraintFamily::volume,
    ConstraintFamily::binding, ConstraintFamily::corotational};

// The effective external load on node i at its current position (node_state.h).
Eigen::Vector3d effective_load(const Loads& loads, const NodeState& s, std::size_t i) {
  Eigen::Vector3d f = loads.external[i];
  for (const ExternalStiffness& e : loads.stiffness) {
    if (static_cast<std::size_t>(e.node) == i) f -= e.stiffness * (s.position[i] - e.reference);
  }
  return f;
}

}  // namespace

ActiveRegion::ActiveRegion(const ConstraintSet& cs, std::span<const std::uint8_t> fixed)
    : fixed_(fixed.begin(), fixed.end()),
      asleep_(fixed.size(), 0),
      frozen_(fixed.begin(), fixed.end()),
      quiet_(fixed.size(), 0),
      inactive_force_(fixed.size(), Eigen::Vector3d::Zero()),
      load_at_sleep_(fixed.size(), Eigen::Vector3d::Zero()),
      front_force_(fixed.size(), Eigen::Vector3d::Zero()) {
  const std::size_t n = fixed.size();
  free_ = static_cast<int>(std::count(fixed.begin(), fixed.end(), 0));
  awake_ = free_;
  // Node -> constraint incidence (CSR), for waking and sleeping a node's constraints.
  std::vector<int> count(n + 1, 0);
  for (ConstraintFamily f : kFamilies) {
    const auto size = static_cast<int>(cs.family_size(f));
    status(f).assign(static_cast<std::size_t>(size), 1);
    for (int c = 0; c < size; ++c) cs.for_each_node(f, c, [&](auto i) { ++count[i + 1]; });
  }
  for (std::size_t i = 0; i < n; ++i) count[i + 1] += count[i];
  incidence_offset_ = count;
  incidence_.resize(static_cast<std::size_t>(count[n]));
  for (ConstraintFamily f : kFamilies) {
    const auto size = static_cast<int>(cs.family_size(f));
    for (int c = 0; c < size; ++c) {
      cs.for_each_node(f, c, [&](auto i) { incidence_[count[i]++] = {f, c}; });
    }
  }
}

bool ActiveRegion::any_awake(const ConstraintSet& cs, ConstraintFamily family, int index) const {
  bool awake = false;
  cs.for_each_node(family, index, [&](auto i) { awake = awake || !frozen_[i]; });
  return awake;
}

void ActiveRegion::wake(int node, const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
                        std::span<const Eigen::Vector3d> v) {
  const auto i = static_cast<std::size_t>(node);
  if (fixed_[i] || !asleep_[i]) return;
  asleep_[i] = frozen_[i] = 0;
  quiet_[i] = 0;
  ++awake_;
  for (int k = incidence_offset_[i]; k < incidence_offset_[i + 1]; ++k) {
    const Incidence& c = incidence_[static_cast<std::size_t>(k)];
    std::uint8_t& active = status(c.family)[static_cast<std::size_t>(c.index)];
    if (active) continue;
    // Inactive until now: none of its nodes moved since it fell inactive, so this is the force
    // that was added then.
    cs.add_force_of(c.family, c.index, x, v, inactive_force_, -1.0);
    active = 1;
  }
  dirty_ = true;
}

void ActiveRegion::wake_all() {
  if (awake_ == free_ && !dirty_) return;
  for (std::size_t i = 0; i < asleep_.size(); ++i) {
    asleep_[i] = 0;
    frozen_[i] = fixed_[i];
    quiet_[i] = 0;
    inactive_force_[i].setZero();
  }
  for (auto& a : active_) std::fill(a.begin(), a.end(), 1);
  awake_ = free_;
  dirty_ = true;
}

bool ActiveRegion::load_wakes(int node, const Eigen::Vector3d& effective, double threshold) const {
  const auto i = static_cast<std::size_t>(node);
  return asleep_[i] && (effective - load_at_sleep_[i]).norm() > threshold;
}

void ActiveRegion::fall_asleep(const ConstraintSet& cs, std::span<const int> nodes, NodeState& s,
                               const Loads& loads) {
  for (const int node : nodes) {
    const auto i = static_cast<std::size_t>(node);
    asleep_[i] = frozen_[i] = 1;
    s.velocity[i].setZero();
    load_at_sleep_[i] = effective_load(loads, s, i);
    --awake_;
  }
  for (const int node : nodes) {
    const auto i = static_cast<std::size_t>(node);
    for (int k = incidence_offset_[i]; k < incidence_offset_[i + 1]; ++k) {
      const Incidence& c = incidence_[static_cast<std::size_t>(k)];
      std::uint8_t& active = status(c.family)[static_cast<std::size_t>(c.index)];
      if (!active || any_awake(cs, c.family, c.index)) continue;
      // Every node now still: its force (no damping: all velocities zero) is frozen with them.
      cs.add_force_of(c.family, c.index, s.position, s.velocity, inactive_force_, 1.0);
      active = 0;
    }
  }
  dirty_ = true;
}

std::span<const int> ActiveRegion::front(const ConstraintSet& cs, const NodeState& s,
                                         const Loads& loads, const SleepThresholds& thresholds) {
  if (dirty_) rebuild(cs);
  // Net force on the asleep nodes of boundary constraints at the new state.
  touched_.clear();
  for (ConstraintFamily f : kFamilies) {
    for (const int c : boundary_[static_cast<std::size_t>(f)]) {
      cs.add_force_of(f, c, s.position, s.velocity, front_force_, 1.0);
      cs.for_each_node(f, c, [&](auto i) {
        if (asleep_[i]) touched_.push_back(static_cast<int>(i));
      });
    }
  }
  woken_.clear();
  for (const int node : touched_) {
    const auto i = static_cast<std::size_t>(node);
    if (front_force_[i].isZero(0)) continue;  // a repeat: already tested (and cleared) below
    const Eigen::Vector3d net = front_force_[i] + inactive_force_[i] + effective_load(loads, s, i) +
                                s.mass[i] * loads.gravity;
    if (net.norm() > 2 * thresholds.force) woken_.push_back(node);
    front_force_[i].setZero();
  }
  for (ConstraintFamily f : kFamilies) {
    for (const int c : boundary_[static_cast<std::size_t>(f)]) {
      cs.for_each_node(f, c, [&](auto i) { front_force_[i].setZero(); });
    }
  }
  return woken_;
}

void ActiveRegion::wake_around(std::span<const int> seeds, int rings, const ConstraintSet& cs,
                               std::span<const Eigen::Vector3d> x,
                               std::span<const Eigen::Vector3d> v) {
  seen_.resize(asleep_.size(), 0);
  ring_.assign(seeds.begin(), seeds.end());  // seeds may alias woken_: copy first
  std::vector<int> all = ring_;
  for (const int i : ring_) seen_[static_cast<std::size_t>(i)] = 1;
  for (int r = 0; r < rings; ++r) {
    std::vector<int> next;
    for (const int node : ring_) {
      const auto i = static_cast<std::size_t>(node);
      for (int k = incidence_offset_[i]; k < incidence_offset_[i + 1]; ++k) {
        const Incidence& c = incidence_[static_cast<std::size_t>(k)];
        cs.for_each_node(c.family, c.index, [&](auto j) {
          if (seen_[j] || fixed_[j]) return;
          seen_[j] = 1;
          next.push_back(static_cast<int>(j));
        });
      }
    }
    all.insert(all.end(), next.begin(), next.end());
    ring_ = std::move(next);
  }
  for (const int i : all) {
    seen_[static_cast<std::size_t>(i)] = 0;
    wake(i, cs, x, v);
  }
}

void ActiveRegion::settle(const ConstraintSet& cs, NodeState& s, const Loads& loads,
                          std::span<const Eigen::Vector3d> net_force,
                          const SleepThresholds& thresholds) {
  if (dirty_) rebuild(cs);
  sleepers_.clear();
  for (const int node : nodes_) {
    const auto i = static_cast<std::size_t>(node);
    if (frozen_[i]) continue;
    const bool quiet =
        s.velocity[i].norm() <= thresholds.velocity && net_force[i].norm() <= thresholds.force;
    quiet_[i] = quiet ? quiet_[i] + 1 : 0;
    if (quiet_[i] >= thresholds.steps) sleepers_.push_back(node);
  }
  if (!sleepers_.empty()) fall_asleep(cs, sleepers_, s, loads);
}

void ActiveRegion::rebuild(const ConstraintSet& cs) {
  nodes_.clear();
  for (std::size_t i = 0; i < frozen_.size(); ++i) {
    if (!frozen_[i]) nodes_.push_back(static_cast<int>(i));
  }
  for (ConstraintFamily f : kFamilies) {
    const auto k = static_cast<std::size_t>(f);
    lists_[k].clear();
    boundary_[k].clear();
    const auto& active = active_[k];
    for (std::size_t c = 0; c < active.size(); ++c) {
      if (!active[c]) continue;
      lists_[k].push_back(static_cast<int>(c));
      bool has_asleep = false;
      cs.for_each_node(f, static_cast<int>(c),
                       [&](auto i) { has_asleep = has_asleep || asleep_[i]; });
      if (has_asleep) boundary_[k].push_back(static_cast<int>(c));
    }
  }
  dirty_ = false;
  ++generation_;
}

ActiveSet ActiveRegion::view(const ConstraintSet& cs) {
  if (dirty_) rebuild(cs);
  if (awake_ == free_) return cs.everything(fixed_);
  ActiveSet a;
  a.distance = IndexList::of(lists_[0]);
  a.area = IndexList::of(lists_[1]);
  a.volume = IndexList::of(lists_[2]);
  a.bindings = IndexList::of(lists_[3]);
  a.corotational = IndexList::of(lists_[4]);
  a.nodes = IndexList::of(nodes_);
  a.frozen = frozen_;
  return a;
}

}  // namespace hvss::tissue
