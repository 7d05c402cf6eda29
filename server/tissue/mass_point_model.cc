#include "server/tissue/mass_point_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "server/tissue/implicit_euler_integrator.h"
#include "server/tissue/model_builder.h"
#include "server/tissue/system_operator.h"
#include "server/tissue/verlet_integrator.h"

namespace hvss::tissue {

struct MassPointModel::Impl {
  std::vector<std::string> names;
  BuiltModel model;
  std::vector<Eigen::Vector3d> rest;
  Loads loads;
  IntegratorKind kind;
  VerletIntegrator verlet;
  ImplicitEulerIntegrator implicit;
  StepStats stats;

  double max_damping_s() const {
    double d = 0;
    for (double x : model.body_damping_s) d = std::max(d, x);
    return d;
  }
  double step_from_omega2(double omega2) const {
    if (!(omega2 > 0)) return std::numeric_limits<double>::infinity();
    const double d = max_damping_s();
    return std::sqrt(d * d + 4.0 / omega2) - d;
  }
};

MassPointModel::MassPointModel(std::vector<BodySpec> bodies, std::vector<Binding> bindings,
                               IntegratorKind kind)
    : impl_(std::make_unique<Impl>()) {
  for (const BodySpec& b : bodies) impl_->names.push_back(b.name);
  impl_->model = build_model(bodies, bindings);
  impl_->rest = impl_->model.state.position;
  impl_->loads.external.assign(impl_->rest.size(), Eigen::Vector3d::Zero());
  impl_->kind = kind;
}

MassPointModel::~MassPointModel() = default;
MassPointModel::MassPointModel(MassPointModel&&) noexcept = default;
MassPointModel& MassPointModel::operator=(MassPointModel&&) noexcept = default;

int MassPointModel::body_count() const { return static_cast<int>(impl_->names.size()); }
const std::string& MassPointModel::body_name(int body) const { return impl_->names.at(body); }
int MassPointModel::node_offset(int body) const { return impl_->model.offsets.at(body); }
int MassPointModel::node_count(int body) const {
  return impl_->model.offsets.at(body + 1) - impl_->model.offsets.at(body);
}
int MassPointModel::node_count() const { return impl_->model.offsets.back(); }

std::span<const Eigen::Vector3d> MassPointModel::positions() const {
  return impl_->model.state.position;
}
std::span<const Eigen::Vector3d> MassPointModel::velocities() const {
  return impl_->model.state.velocity;
}
std::span<const Eigen::Vector3d> MassPointModel::rest_positions() const { return impl_->rest; }
std::span<const double> MassPointModel::masses() const { return impl_->model.state.mass; }
bool MassPointModel::is_fixed(int node) const { return impl_->model.state.fixed.at(node) != 0; }

void MassPointModel::set_external_force(int node, const Eigen::Vector3d& f) {
  impl_->loads.external.at(node) = f;
}
void MassPointModel::clear_external_forces() {
  std::fill(impl_->loads.external.begin(), impl_->loads.external.end(), Eigen::Vector3d::Zero());
}
void MassPointModel::set_gravity(const Eigen::Vector3d& g) { impl_->loads.gravity = g; }

IntegratorKind MassPointModel::integrator() const { return impl_->kind; }
void MassPointModel::set_solver_options(const ImplicitSolverOptions& options) {
  impl_->implicit.set_options(options);
}

void MassPointModel::step(double dt) {
  if (!(dt > 0)) throw std::invalid_argument("MassPointModel::step: dt must be > 0");
  Impl& m = *impl_;
  if (m.kind == IntegratorKind::verlet) {
    m.verlet.step(m.model.constraints, m.model.state, m.loads, dt);
    m.stats = {};
  } else {
    const CgResult r = m.implicit.step(m.model.constraints, m.model.state, m.loads, dt);
    m.stats = {r.iterations, r.relative_residual, r.converged};
  }
}
const StepStats& MassPointModel::last_step_stats() const { return impl_->stats; }

void MassPointModel::move_node(int node, const Eigen::Vector3d& position) {
  move_node(node, position, Eigen::Vector3d::Zero());
}
void MassPointModel::move_node(int node, const Eigen::Vector3d& position,
                               const Eigen::Vector3d& velocity) {
  NodeState& s = impl_->model.state;
  if (s.fixed.at(node)) return;
  s.position[node] = position;
  s.velocity[node] = velocity;
}

void MassPointModel::internal_forces(std::span<Eigen::Vector3d> out) const {
  if (static_cast<int>(out.size()) != node_count()) {
    throw std::invalid_argument("MassPointModel::internal_forces: wrong output size");
  }
  std::fill(out.begin(), out.end(), Eigen::Vector3d::Zero());
  const NodeState& s = impl_->model.state;
  impl_->model.constraints.add_forces(s.position, s.velocity, out, nullptr);
}

double MassPointModel::potential_energy() const {
  const NodeState& s = impl_->model.state;
  double e = impl_->model.constraints.energy(s.position);
  for (std::size_t i = 0; i < s.position.size(); ++i) {
    e -= s.mass[i] * impl_->loads.gravity.dot(s.position[i]);
  }
  return e;
}

double MassPointModel::kinetic_energy() const {
  const NodeState& s = impl_->model.state;
  double e = 0;
  for (std::size_t i = 0; i < s.velocity.size(); ++i) {
    e += 0.5 * s.mass[i] * s.velocity[i].squaredNorm();
  }
  return e;
}

bool MassPointModel::finite() const {
  const NodeState& s = impl_->model.state;
  for (std::size_t i = 0; i < s.position.size(); ++i) {
    if (!s.position[i].allFinite() || !s.velocity[i].allFinite()) return false;
  }
  return true;
}

double MassPointModel::explicit_step_limit_estimate() const {
  const NodeState& s = impl_->model.state;
  const ConstraintSet& cs = impl_->model.constraints;
  const std::size_t n = s.position.size();
  Linearisation lin;
  std::vector<Eigen::Vector3d> scratch(n, Eigen::Vector3d::Zero());
  cs.add_forces(s.position, s.velocity, scratch, &lin);

  // Power iteration on S = M^-1/2 K M^-1/2 restricted to free nodes; Rayleigh quotient z.Sz.
  std::vector<double> inv_sqrt_m(n);
  for (std::size_t i = 0; i < n; ++i) {
    inv_sqrt_m[i] = s.fixed[i] || !(s.mass[i] > 0) ? 0.0 : 1.0 / std::sqrt(s.mass[i]);
  }
  std::mt19937 rng(12345);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> z(n), p(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    z[i] = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * (inv_sqrt_m[i] > 0 ? 1 : 0);
  }
  double lambda = 0;
  for (int it = 0; it < 300; ++it) {
    double norm = 0;
    for (const auto& zi : z) norm += zi.squaredNorm();
    norm = std::sqrt(norm);
    if (!(norm > 0)) break;
    for (std::size_t i = 0; i < n; ++i) {
      z[i] /= norm;
      p[i] = inv_sqrt_m[i] * z[i];
    }
    apply_system(cs, lin, s.mass, s.fixed, {0, 0, 1}, p, y);
    double rq = 0;
    for (std::size_t i = 0; i < n; ++i) {
      y[i] *= inv_sqrt_m[i];
      rq += z[i].dot(y[i]);
    }
    lambda = rq;
    z.swap(y);
  }
  return impl_->step_from_omega2(lambda);
}

double MassPointModel::explicit_step_limit_bound() const {
  const NodeState& s = impl_->model.state;
  const ConstraintSet& cs = impl_->model.constraints;
  const std::size_t n = s.position.size();
  Linearisation lin;
  std::vector<Eigen::Vector3d> scratch(n, Eigen::Vector3d::Zero());
  cs.add_forces(s.position, s.velocity, scratch, &lin);

  // Gershgorin on S = M^-1/2 K M^-1/2: lambda_max <= max_i sum_j |S_ij|, and a constraint with
  // gradients g_a adds k |g_a| |g_b| / sqrt(m_a m_b) to |S_ab| (a rank-one block's norm).
  std::vector<double> w(n);  // 1/sqrt(m) for free nodes, 0 for fixed
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = s.fixed[i] || !(s.mass[i] > 0) ? 0.0 : 1.0 / std::sqrt(s.mass[i]);
  }
  std::vector<double> row(n, 0.0);
  auto add = [&](double k, std::span<const mesh::Index> nodes, std::span<const double> gnorm) {
    double sum = 0;
    for (std::size_t b = 0; b < nodes.size(); ++b) sum += gnorm[b] * w[nodes[b]];
    for (std::size_t a = 0; a < nodes.size(); ++a)
      row[nodes[a]] += k * gnorm[a] * w[nodes[a]] * sum;
  };
  for (std::size_t c = 0; c < cs.distance.size(); ++c) {
    const DistanceConstraint& d = cs.distance[c];
    const double g = lin.distance_grad[c].norm();
    const double gn[2] = {g, g};
    add(d.stiffness, d.nodes, gn);
    // The stretched-edge curvature block g_c (I - n n^T) has norm g_c in all four blocks.
    const double curv = lin.distance_curvature[c];
    const double wi = w[d.nodes[0]], wj = w[d.nodes[1]];
    row[d.nodes[0]] += curv * wi * (wi + wj);
    row[d.nodes[1]] += curv * wj * (wi + wj);
  }
  for (std::size_t c = 0; c < cs.area.size(); ++c) {
    double gn[3];
    for (int a = 0; a < 3; ++a) gn[a] = lin.area_grad[c][a].norm();
    add(cs.area[c].stiffness, cs.area[c].nodes, gn);
  }
  for (std::size_t c = 0; c < cs.volume.size(); ++c) {
    double gn[4];
    for (int a = 0; a < 4; ++a) gn[a] = lin.volume_grad[c][a].norm();
    add(cs.volume[c].stiffness, cs.volume[c].nodes, gn);
  }
  for (const BindingSpring& b : cs.bindings) {
    const mesh::Index nodes[5] = {b.node, b.tet[0], b.tet[1], b.tet[2], b.tet[3]};
    const double gn[5] = {1, std::abs(b.weights[0]), std::abs(b.weights[1]), std::abs(b.weights[2]),
                          std::abs(b.weights[3])};
    add(b.stiffness, nodes, gn);
  }
  double lambda = 0;
  for (std::size_t i = 0; i < n; ++i) lambda = std::max(lambda, row[i]);
  return impl_->step_from_omega2(lambda);
}

}  // namespace hvss::tissue
