#include "server/tissue/mass_point_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "common/stats/thread_cpu_time.h"
#include "server/tissue/active_region.h"
#include "server/tissue/implicit_euler_integrator.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/model_builder.h"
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
  SolverTotals totals;
  ImplicitSolverOptions options;
  std::function<double()> clock;    // options.clock, or this thread's CPU time
  ActiveRegion region;              // region sleeping (active_region.h)
  std::vector<int> stiffness_slot;  // per node: index into loads.stiffness, or -1

  std::vector<Eigen::Vector3d> saved_position, saved_velocity;  // a step to redo (step())

  // A node touched (a load, a placement) wakes with its ring of neighbours: the front then
  // starts one layer out.
  void wake_node(int node) {
    if (!region.asleep(node)) return;
    const int seed[1] = {node};
    region.wake_around(seed, 1, model.constraints, model.state.position, model.state.velocity);
  }
  // A load change on an asleep node wakes it only beyond sleep_force (the server re-sets its
  // contact loads every step, and rounding changes them in the last bits).
  void load_changed(int node, const Eigen::Vector3d& effective) {
    if (region.load_wakes(node, effective, options.sleep_force)) wake_node(node);
  }
  SleepThresholds thresholds() const {
    return {options.sleep_velocity, options.sleep_force, options.sleep_steps};
  }

  void drop_stiffness(int node) {
    const int slot = stiffness_slot[node];
    if (slot < 0) return;
    auto& list = loads.stiffness;
    stiffness_slot[list.back().node] = slot;
    list[slot] = list.back();
    list.pop_back();
    stiffness_slot[node] = -1;
  }

  void wake() { region.wake_all(); }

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
  impl_->implicit.set_options(impl_->options);
  impl_->clock = stats::thread_cpu_seconds;
  for (const BodySpec& b : bodies) impl_->names.push_back(b.name);
  impl_->model = build_model(bodies, bindings);
  impl_->rest = impl_->model.state.position;
  impl_->loads.external.assign(impl_->rest.size(), Eigen::Vector3d::Zero());
  impl_->stiffness_slot.assign(impl_->rest.size(), -1);
  impl_->region = ActiveRegion(impl_->model.constraints, impl_->model.state.fixed);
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

// A load change on an asleep node beyond sleep_force wakes it (active_region.h); the new load
// is its effective load at its frozen position (a stiffness load is anchored there).
void MassPointModel::set_external_force(int node, const Eigen::Vector3d& f) {
  Eigen::Vector3d& slot = impl_->loads.external.at(node);
  slot = f;
  impl_->drop_stiffness(node);
  impl_->load_changed(node, f);
}
void MassPointModel::set_external_force(int node, const Eigen::Vector3d& f,
                                        const Eigen::Matrix3d& stiffness) {
  Impl& m = *impl_;
  Eigen::Vector3d& slot = m.loads.external.at(node);
  slot = f;
  m.load_changed(node, f);
  if (stiffness.isZero(0)) {
    m.drop_stiffness(node);
    return;
  }
  if (m.stiffness_slot[node] < 0) {
    m.stiffness_slot[node] = static_cast<int>(m.loads.stiffness.size());
    m.loads.stiffness.push_back({node, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero()});
  }
  ExternalStiffness& e = m.loads.stiffness[m.stiffness_slot[node]];
  e.stiffness = stiffness;
  e.reference = m.model.state.position[node];
}
void MassPointModel::clear_external_forces() {
  Impl& m = *impl_;
  for (const ExternalStiffness& e : m.loads.stiffness) m.stiffness_slot[e.node] = -1;
  m.loads.stiffness.clear();
  for (int i = 0; i < node_count(); ++i) {
    Eigen::Vector3d& f = m.loads.external[static_cast<std::size_t>(i)];
    if (f.isZero(0)) continue;
    f.setZero();
    m.load_changed(i, f);
  }
}
void MassPointModel::set_gravity(const Eigen::Vector3d& g) {
  if (impl_->loads.gravity != g) impl_->wake();
  impl_->loads.gravity = g;
}

IntegratorKind MassPointModel::integrator() const { return impl_->kind; }
void MassPointModel::set_solver_options(const ImplicitSolverOptions& options) {
  impl_->options = options;
  impl_->clock = options.clock ? options.clock : std::function<double()>(stats::thread_cpu_seconds);
  impl_->implicit.set_options(options);
  impl_->wake();
}
const ImplicitSolverOptions& MassPointModel::solver_options() const { return impl_->options; }
bool MassPointModel::asleep() const {
  return impl_->region.everything_asleep() && impl_->region.free_count() > 0;
}
bool MassPointModel::asleep(int node) const { return impl_->region.asleep(node); }
int MassPointModel::awake_node_count() const { return impl_->region.awake_count(); }
void MassPointModel::wake() { impl_->wake(); }

void MassPointModel::step(double dt) {
  if (!(dt > 0)) throw std::invalid_argument("MassPointModel::step: dt must be > 0");
  Impl& m = *impl_;
  if (asleep()) {  // nothing changed since the model came to rest: the step would be a no-op
    m.stats = {};
    m.stats.asleep = true;
    return;
  }
  ConstraintSet& cs = m.model.constraints;
  NodeState& s = m.model.state;
  const SleepThresholds thresholds = m.thresholds();
  // Region sleeping's active-set iteration (active_region.h): a step whose wake front is not
  // quiet is redone with the front woken, widened by 1, 2, 3, 4, 5 rings (15 layers in all;
  // doubling rings reached as far but woke up to 8 layers more than a front needed), then with
  // every node awake; already after the second retry when more than half of the free nodes are
  // awake by then (a contact starting on the kidney would take 3-5 retries of most of the organ,
  // its p99 steps; solving it whole from there takes a third off its p99 step at the same force
  // error, docs/PERFORMANCE.md; a local touch on a small bar settles within the first two).
  constexpr int kMaxRetries = 5;
  constexpr int kRetriesBeforeWhole = 2;
  const bool may_retry = m.options.sleeping && m.region.awake_count() < m.region.free_count();
  if (may_retry) {
    m.saved_position = s.position;
    m.saved_velocity = s.velocity;
    if (m.kind == IntegratorKind::implicit_euler) m.implicit.save_warm_start();
  }
  std::span<const Eigen::Vector3d> net_force;
  int iterations = 0;
  // The step's deadline (ImplicitSolverOptions::step_budget), shared by its retries.
  CgDeadline deadline;
  if (m.options.step_budget > 0 && m.kind == IntegratorKind::implicit_euler) {
    deadline = {&m.clock, m.clock() + m.options.step_budget, m.options.cg_budget_min_iterations};
  }
  for (int attempt = 0;; ++attempt) {
    const ActiveSet active = m.region.view(cs);
    m.stats = {};
    if (m.kind == IntegratorKind::verlet) {
      m.verlet.step(cs, s, m.loads, dt, active);
      net_force = m.verlet.net_force();
    } else {
      const CgResult r =
          m.implicit.step(cs, s, m.loads, dt, active, m.region.generation(), deadline);
      iterations += r.iterations;
      m.stats = {iterations, r.relative_residual, r.converged, false};
      m.stats.budget_hit = r.out_of_time || m.implicit.deferred_work();
      net_force = m.implicit.net_force();
    }
    m.stats.awake_nodes = m.region.awake_count();
    m.stats.sleep_retries = attempt;
    if (!may_retry) break;
    const std::span<const int> woken = m.region.front(cs, s, m.loads, thresholds);
    if (woken.empty()) break;
    // Out of time (a retry would not even get through its linearisation): keep this attempt and
    // wake the front for the next step (its nodes and their all-asleep constraints have not
    // moved, so waking them after the step is exact), which would otherwise wait for a step
    // with time for a retry, and might never get one.
    if (deadline.clock != nullptr && (*deadline.clock)() + m.implicit.setup_cost() >= deadline.at) {
      m.region.wake_around(woken, 1, cs, s.position, s.velocity);
      m.stats.budget_hit = true;
      break;
    }
    s.position = m.saved_position;
    s.velocity = m.saved_velocity;
    if (m.kind == IntegratorKind::implicit_euler) m.implicit.restore_warm_start();
    // Still not quiet after the widened retries: the disturbance reaches further than 15 layers,
    // so solve it whole (a front left to advance over the next steps lags the awake run's tool
    // force by up to 0.07 N on the kidney scene).
    if (attempt == kMaxRetries ||
        (attempt >= kRetriesBeforeWhole && 2 * m.region.awake_count() > m.region.free_count())) {
      m.region.wake_all();
    } else {
      m.region.wake_around(woken, attempt + 1, cs, s.position, s.velocity);
    }
  }
  ++m.totals.steps;
  m.totals.cg_iterations += iterations;
  if (m.stats.budget_hit) {
    ++m.totals.budget_hits;
    m.totals.worst_residual_left =
        std::max(m.totals.worst_residual_left, m.stats.cg_relative_residual);
  }
  if (!m.options.sleeping) return;
  // Per node, both thresholds (the net force so that a loaded node far from equilibrium never
  // sleeps at a turning point where its velocity passes zero).
  m.region.settle(cs, s, m.loads, net_force, thresholds);
  if (asleep()) m.implicit.reset_warm_start();
}
const StepStats& MassPointModel::last_step_stats() const { return impl_->stats; }
const SolverTotals& MassPointModel::solver_totals() const { return impl_->totals; }

void MassPointModel::move_node(int node, const Eigen::Vector3d& position) {
  move_node(node, position, Eigen::Vector3d::Zero());
}
void MassPointModel::move_node(int node, const Eigen::Vector3d& position,
                               const Eigen::Vector3d& velocity) {
  NodeState& s = impl_->model.state;
  if (s.fixed.at(node)) return;
  impl_->wake_node(node);
  s.position[node] = position;
  s.velocity[node] = velocity;
}

void MassPointModel::internal_forces(std::span<Eigen::Vector3d> out) const {
  if (static_cast<int>(out.size()) != node_count()) {
    throw std::invalid_argument("MassPointModel::internal_forces: wrong output size");
  }
  std::fill(out.begin(), out.end(), Eigen::Vector3d::Zero());
  const NodeState& s = impl_->model.state;
  impl_->model.constraints.add_forces(s.position, s.velocity, out);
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

namespace {

// K (Gauss-Newton, free nodes only) at the current state, and W = M^-1/2 on free nodes.
struct Stiffness {
  LinearisedSystem k;
  std::vector<double> w;
};

Stiffness stiffness_at(const BuiltModel& model) {
  const NodeState& s = model.state;
  const std::size_t n = s.position.size();
  Stiffness out;
  std::vector<Eigen::Vector3d> scratch(n, Eigen::Vector3d::Zero());
  out.k.linearise(model.constraints, s.position, s.velocity, s.mass, s.fixed, {0, 0, 1}, scratch,
                  {});
  out.w.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.w[i] = s.fixed[i] || !(s.mass[i] > 0) ? 0.0 : 1.0 / std::sqrt(s.mass[i]);
  }
  return out;
}

}  // namespace

double MassPointModel::explicit_step_limit_estimate() const {
  const Stiffness st = stiffness_at(impl_->model);
  const std::size_t n = st.w.size();
  // Power iteration on S = W K W; the Rayleigh quotient z.Sz approaches lambda_max from below.
  std::mt19937 rng(12345);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> z(n), p(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    z[i] = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * (st.w[i] > 0 ? 1 : 0);
  }
  double lambda = 0;
  for (int it = 0; it < 300; ++it) {
    double norm = 0;
    for (const auto& zi : z) norm += zi.squaredNorm();
    norm = std::sqrt(norm);
    if (!(norm > 0)) break;
    for (std::size_t i = 0; i < n; ++i) {
      z[i] /= norm;
      p[i] = st.w[i] * z[i];
    }
    st.k.apply(p, y);
    double rq = 0;
    for (std::size_t i = 0; i < n; ++i) {
      y[i] *= st.w[i];
      rq += z[i].dot(y[i]);
    }
    lambda = rq;
    z.swap(y);
  }
  return impl_->step_from_omega2(lambda);
}

double MassPointModel::explicit_step_limit_bound() const {
  // Gershgorin: lambda_max(W K W) <= max_i sum_j |(W K W)_ij|.
  const Stiffness st = stiffness_at(impl_->model);
  std::vector<double> row(st.w.size());
  st.k.gershgorin_rows(st.w, row);
  double lambda = 0;
  for (double r : row) lambda = std::max(lambda, r);
  return impl_->step_from_omega2(lambda);
}

}  // namespace hvss::tissue
