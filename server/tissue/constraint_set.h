#pragma once
// All constraints of a model (every body, global node numbering): their forces (Teschner 2004,
// Eq. 6-7) and energy. Bodies of the mass-point tier carry distance, area and volume
// constraints; bodies of the FEM tier carry corotational tetrahedra (corotational_tet.h)
// instead; bindings tie any of them. The implicit integrator's linearisation is in
// linearised_system.h.

#include <Eigen/Core>

#include <array>
#include <span>
#include <vector>

#include "server/tissue/area_constraint.h"
#include "server/tissue/binding.h"
#include "server/tissue/corotational_tet.h"
#include "server/tissue/distance_constraint.h"
#include "server/tissue/volume_constraint.h"

namespace hvss::tissue {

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

  double energy(std::span<const Eigen::Vector3d> x) const;
};

}  // namespace hvss::tissue
