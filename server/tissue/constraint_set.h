#pragma once
// All constraints of a model (every body, global node numbering): their forces (Teschner 2004,
// Eq. 6-7) and energy. Bodies of the mass-point tier carry distance, area and volume
// constraints; bodies of the FEM tier carry corotational tetrahedra (corotational_tet.h)
// instead; bindings tie any of them. The implicit integrator's linearisation is in
// linearised_system.h.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "server/tissue/active_set.h"
#include "server/tissue/area_constraint.h"
#include "server/tissue/binding.h"
#include "server/tissue/corotational_tet.h"
#include "server/tissue/distance_constraint.h"
#include "server/tissue/volume_constraint.h"

namespace hvss::tissue {

enum class ConstraintFamily : std::uint8_t { distance, area, volume, binding, corotational };
inline constexpr int kConstraintFamilies = 5;

struct ConstraintSet {
  std::vector<DistanceConstraint> distance;
  std::vector<AreaConstraint> area;
  std::vector<VolumeConstraint> volume;
  std::vector<BindingSpring> bindings;
  std::vector<CorotationalTet> corotational;

  std::size_t size() const {
    return distance.size() + area.size() + volume.size() + bindings.size() + corotational.size();
  }

  // f += internal force of every constraint, F_i = (-k C - k_d sum_j dC/dx_j . v_j) dC/dx_i
  // (Teschner 2004, Eq. 6-7), of every binding and of every corotational tetrahedron. Returns the
  // potential energy sum 1/2 k C^2 (+ bindings, + element energies).
  double add_forces(std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                    std::span<Eigen::Vector3d> f) const;
  // The same over the constraints of `active` only (region sleeping); returns their energy.
  double add_forces(std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                    std::span<Eigen::Vector3d> f, const ActiveSet& active) const;
  // f += sign x the force of one constraint on its nodes.
  void add_force_of(ConstraintFamily family, int index, std::span<const Eigen::Vector3d> x,
                    std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f,
                    double sign) const;

  // Every constraint and every node, with `fixed` as the Dirichlet mask (no region sleeping).
  ActiveSet everything(std::span<const std::uint8_t> fixed) const;
  std::size_t family_size(ConstraintFamily family) const;
  // fn(the constraint vector of one family).
  template <class Fn>
  decltype(auto) visit_family(ConstraintFamily family, Fn&& fn) const {
    switch (family) {
      case ConstraintFamily::distance:
        return fn(distance);
      case ConstraintFamily::area:
        return fn(area);
      case ConstraintFamily::volume:
        return fn(volume);
      case ConstraintFamily::binding:
        return fn(bindings);
      case ConstraintFamily::corotational:
        break;
    }
    return fn(corotational);
  }
  // Calls visit(node) for each node of one constraint.
  template <class Visit>
  void for_each_node(ConstraintFamily family, int index, Visit&& visit) const {
    visit_family(family, [&](const auto& family_constraints) {
      const auto& c = family_constraints[static_cast<std::size_t>(index)];
      if constexpr (std::is_same_v<std::decay_t<decltype(c)>, BindingSpring>) {
        visit(c.node);
        for (auto n : c.tet) visit(n);
      } else {
        for (auto n : c.nodes) visit(n);
      }
    });
  }

  double energy(std::span<const Eigen::Vector3d> x) const;
};

}  // namespace hvss::tissue
