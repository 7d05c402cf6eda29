#pragma once
// All constraints of a model (every body, global node numbering) and the two things the
// integrators need from them: forces (Teschner 2004, Eq. 6-7) and, for the implicit integrator,
// the gradients at the current state, cached so that the matrix-free system product
// (system_operator.h) does not recompute them in every conjugate-gradient iteration.

#include <Eigen/Core>

#include <array>
#include <span>
#include <vector>

#include "server/tissue/area_constraint.h"
#include "server/tissue/binding.h"
#include "server/tissue/distance_constraint.h"
#include "server/tissue/volume_constraint.h"

namespace hvss::tissue {

// Gradients dC/dx of every scalar constraint at one state, in ConstraintSet order.
struct Linearisation {
  std::vector<Eigen::Vector3d> distance_grad;  // dC/dx_j (dC/dx_i is its negative)
  std::vector<double> distance_curvature;      // DistanceConstraint::stretched_curvature
  std::vector<std::array<Eigen::Vector3d, 3>> area_grad;
  std::vector<std::array<Eigen::Vector3d, 4>> volume_grad;
};

struct ConstraintSet {
  std::vector<DistanceConstraint> distance;
  std::vector<AreaConstraint> area;
  std::vector<VolumeConstraint> volume;
  std::vector<BindingSpring> bindings;

  std::size_t size() const {
    return distance.size() + area.size() + volume.size() + bindings.size();
  }

  // f += internal force of every constraint, F_i = (-k C - k_d sum_j dC/dx_j . v_j) dC/dx_i
  // (Teschner 2004, Eq. 6-7), and of every binding. Returns the potential energy
  // sum 1/2 k C^2 (+ bindings). With `lin`, also stores the gradients.
  double add_forces(std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                    std::span<Eigen::Vector3d> f, Linearisation* lin) const;

  double energy(std::span<const Eigen::Vector3d> x) const;
};

}  // namespace hvss::tissue
