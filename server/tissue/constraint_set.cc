#include "server/tissue/constraint_set.h"

#include <cmath>

namespace hvss::tissue {
namespace {

// One family of scalar constraints on N nodes (area, volume); distance is specialised below
// because its two gradients are opposite.
template <class Constraint, std::size_t N = Constraint::kNodes>
double add_family_forces(std::span<const Constraint> cs, std::span<const Eigen::Vector3d> x,
                         std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f) {
  double energy = 0;
  std::array<Eigen::Vector3d, N> g;
  for (const Constraint& k : cs) {
    const double value = k.evaluate(x, g);
    double rate = 0;  // dC/dt = sum_j dC/dx_j . v_j
    for (std::size_t a = 0; a < N; ++a) rate += g[a].dot(v[k.nodes[a]]);
    const double s = -k.stiffness * value - k.damping * rate;
    for (std::size_t a = 0; a < N; ++a) f[k.nodes[a]] += s * g[a];
    energy += 0.5 * k.stiffness * value * value;
  }
  return energy;
}

double add_distance_forces(std::span<const DistanceConstraint> cs,
                           std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                           std::span<Eigen::Vector3d> f) {
  double energy = 0;
  std::array<Eigen::Vector3d, 2> g;
  for (const DistanceConstraint& k : cs) {
    const double value = k.evaluate(x, g);
    const double rate = g[1].dot(v[k.nodes[1]] - v[k.nodes[0]]);
    const Eigen::Vector3d force = (-k.stiffness * value - k.damping * rate) * g[1];
    f[k.nodes[1]] += force;
    f[k.nodes[0]] -= force;
    energy += 0.5 * k.stiffness * value * value;
  }
  return energy;
}

double add_binding_forces(std::span<const BindingSpring> bs, std::span<const Eigen::Vector3d> x,
                          std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f) {
  double energy = 0;
  for (const BindingSpring& b : bs) {
    const Eigen::Vector3d d = b.offset(x);
    const Eigen::Vector3d force = -b.stiffness * d - b.damping * b.offset(v);  // on the node
    f[b.node] += force;
    for (int a = 0; a < 4; ++a) f[b.tet[a]] -= b.weights[a] * force;
    energy += 0.5 * b.stiffness * d.squaredNorm();
  }
  return energy;
}

double add_corotational_forces(std::span<const CorotationalTet> ts,
                               std::span<const Eigen::Vector3d> x,
                               std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f) {
  double energy = 0;
  std::array<Eigen::Vector3d, 4> g;
  for (const CorotationalTet& t : ts) {
    energy += t.forces(x, v, g);
    for (int a = 0; a < 4; ++a) f[t.nodes[a]] += g[a];
  }
  return energy;
}

}  // namespace

double ConstraintSet::add_forces(std::span<const Eigen::Vector3d> x,
                                 std::span<const Eigen::Vector3d> v,
                                 std::span<Eigen::Vector3d> f) const {
  double e = add_distance_forces(distance, x, v, f);
  e += add_family_forces<AreaConstraint>(area, x, v, f);
  e += add_family_forces<VolumeConstraint>(volume, x, v, f);
  e += add_binding_forces(bindings, x, v, f);
  e += add_corotational_forces(corotational, x, v, f);
  return e;
}

double ConstraintSet::energy(std::span<const Eigen::Vector3d> x) const {
  double e = 0;
  std::array<Eigen::Vector3d, 4> g4;
  std::array<Eigen::Vector3d, 3> g3;
  std::array<Eigen::Vector3d, 2> g2;
  for (const auto& c : distance) e += 0.5 * c.stiffness * std::pow(c.evaluate(x, g2), 2);
  for (const auto& c : area) e += 0.5 * c.stiffness * std::pow(c.evaluate(x, g3), 2);
  for (const auto& c : volume) e += 0.5 * c.stiffness * std::pow(c.evaluate(x, g4), 2);
  for (const auto& b : bindings) e += 0.5 * b.stiffness * b.offset(x).squaredNorm();
  for (const auto& t : corotational) e += t.evaluate(x).energy;
  return e;
}

}  // namespace hvss::tissue
