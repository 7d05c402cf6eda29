#include "server/tissue/constraint_set.h"

#include <cmath>

namespace hvss::tissue {
namespace {

// One constraint's force (Teschner 2004, Eq. 6-7) times `sign` added to f; returns its energy.
// Area and volume: F_i = (-k C - k_d sum_j dC/dx_j . v_j) dC/dx_i.
template <class Constraint, std::size_t N = Constraint::kNodes>
double add_scalar_force(const Constraint& k, std::span<const Eigen::Vector3d> x,
                        std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f,
                        double sign) {
  std::array<Eigen::Vector3d, N> g;
  const double value = k.evaluate(x, g);
  double rate = 0;  // dC/dt = sum_j dC/dx_j . v_j
  for (std::size_t a = 0; a < N; ++a) rate += g[a].dot(v[k.nodes[a]]);
  const double s = sign * (-k.stiffness * value - k.damping * rate);
  for (std::size_t a = 0; a < N; ++a) f[k.nodes[a]] += s * g[a];
  return 0.5 * k.stiffness * value * value;
}

// Distance: its two gradients are opposite.
double add_force(const DistanceConstraint& k, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f, double sign) {
  std::array<Eigen::Vector3d, 2> g;
  const double value = k.evaluate(x, g);
  const double rate = g[1].dot(v[k.nodes[1]] - v[k.nodes[0]]);
  const Eigen::Vector3d force = (sign * (-k.stiffness * value - k.damping * rate)) * g[1];
  f[k.nodes[1]] += force;
  f[k.nodes[0]] -= force;
  return 0.5 * k.stiffness * value * value;
}
double add_force(const AreaConstraint& k, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f, double sign) {
  return add_scalar_force(k, x, v, f, sign);
}
double add_force(const VolumeConstraint& k, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f, double sign) {
  return add_scalar_force(k, x, v, f, sign);
}
double add_force(const BindingSpring& b, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f, double sign) {
  const Eigen::Vector3d d = b.offset(x);
  const Eigen::Vector3d force = sign * (-b.stiffness * d - b.damping * b.offset(v));  // on the node
  f[b.node] += force;
  for (int a = 0; a < 4; ++a) f[b.tet[a]] -= b.weights[a] * force;
  return 0.5 * b.stiffness * d.squaredNorm();
}
double add_force(const CorotationalTet& t, std::span<const Eigen::Vector3d> x,
                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f, double sign) {
  std::array<Eigen::Vector3d, 4> g;
  const double energy = t.forces(x, v, g);
  for (int a = 0; a < 4; ++a) f[t.nodes[a]] += sign * g[a];
  return energy;
}

template <class Constraint>
double add_family(const std::vector<Constraint>& cs, IndexList which,
                  std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                  std::span<Eigen::Vector3d> f) {
  double energy = 0;
  for (std::size_t k = 0; k < which.size(); ++k) {
    energy += add_force(cs[static_cast<std::size_t>(which[k])], x, v, f, 1.0);
  }
  return energy;
}

}  // namespace

double ConstraintSet::add_forces(std::span<const Eigen::Vector3d> x,
                                 std::span<const Eigen::Vector3d> v,
                                 std::span<Eigen::Vector3d> f) const {
  return add_forces(x, v, f, everything({}));
}

double ConstraintSet::add_forces(std::span<const Eigen::Vector3d> x,
                                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f,
                                 const ActiveSet& active) const {
  double e = add_family(distance, active.distance, x, v, f);
  e += add_family(area, active.area, x, v, f);
  e += add_family(volume, active.volume, x, v, f);
  e += add_family(bindings, active.bindings, x, v, f);
  e += add_family(corotational, active.corotational, x, v, f);
  return e;
}

void ConstraintSet::add_force_of(ConstraintFamily family, int index,
                                 std::span<const Eigen::Vector3d> x,
                                 std::span<const Eigen::Vector3d> v, std::span<Eigen::Vector3d> f,
                                 double sign) const {
  visit_family(family, [&](const auto& cs) {
    add_force(cs[static_cast<std::size_t>(index)], x, v, f, sign);
  });
}

std::size_t ConstraintSet::family_size(ConstraintFamily family) const {
  return visit_family(family, [](const auto& cs) { return cs.size(); });
}

ActiveSet ConstraintSet::everything(std::span<const std::uint8_t> fixed) const {
  ActiveSet a;
  a.distance = IndexList::all(distance.size());
  a.area = IndexList::all(area.size());
  a.volume = IndexList::all(volume.size());
  a.bindings = IndexList::all(bindings.size());
  a.corotational = IndexList::all(corotational.size());
  a.nodes = IndexList::all(fixed.size());
  a.frozen = fixed;
  return a;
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
