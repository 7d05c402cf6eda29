#pragma once
// The tissue model: mass points connected by the normalised distance, area and volume
// constraints of Teschner et al. 2004, several bodies (kidney + tumour) tied by zero-length
// binding springs, fixed nodes as boundary conditions, advanced by explicit Verlet (Teschner) or
// linearised backward Euler (Baraff & Witkin 1998). Units SI. Not thread-safe: one owner thread.

#include <Eigen/Core>

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "server/tissue/body_spec.h"
#include "server/tissue/material.h"
#include "server/tissue/solver_options.h"

namespace hvss::tissue {

enum class IntegratorKind { verlet, implicit_euler };

class MassPointModel {
 public:
  // Throws std::invalid_argument on inconsistent input (see model_builder.h).
  MassPointModel(std::vector<BodySpec> bodies, std::vector<Binding> bindings, IntegratorKind);
  ~MassPointModel();
  MassPointModel(MassPointModel&&) noexcept;
  MassPointModel& operator=(MassPointModel&&) noexcept;

  int body_count() const;
  const std::string& body_name(int body) const;
  // Global node numbering: the bodies' nodes concatenated in order.
  int node_offset(int body) const;
  int node_count(int body) const;
  int node_count() const;

  std::span<const Eigen::Vector3d> positions() const;
  std::span<const Eigen::Vector3d> velocities() const;
  std::span<const Eigen::Vector3d> rest_positions() const;
  std::span<const double> masses() const;  // lumped: density x 1/4 of each incident tet volume
  bool is_fixed(int node) const;

  // External forces (contacts) applied in every following step until cleared [N]; a constant
  // force (this overload drops any stiffness the node's load had).
  void set_external_force(int node, const Eigen::Vector3d& f);
  // A position-dependent contact load given with its stiffness K = -df/dx (symmetric PSD, N/m):
  // in the following steps the node feels f - K (x - x0), x0 its position now. The implicit
  // integrator treats K implicitly (node_state.h), so a stiff contact does not chatter.
  void set_external_force(int node, const Eigen::Vector3d& f, const Eigen::Matrix3d& stiffness);
  void clear_external_forces();
  void set_gravity(const Eigen::Vector3d& g);  // [m/s^2], default zero

  IntegratorKind integrator() const;
  // Also the sleeping options (both integrators); setting options wakes the model.
  void set_solver_options(const ImplicitSolverOptions& options);
  const ImplicitSolverOptions& solver_options() const;
  // Advance by dt [s]: one step of the chosen integrator (Verlet may be called with a smaller dt).
  void step(double dt);
  const StepStats& last_step_stats() const;
  // Since construction: steps, CG products, steps that hit ImplicitSolverOptions::step_budget.
  const SolverTotals& solver_totals() const;
  // Sleeping (ImplicitSolverOptions::sleeping; per node, active_region.h): asleep() is true while
  // every free node sleeps and step() is a no-op. A load change beyond sleep_force on a node and
  // move_node wake that node, the wake front its neighbours; set_gravity, set_solver_options and
  // wake() wake every node (e.g. after editing state).
  bool asleep() const;
  bool asleep(int node) const;
  int awake_node_count() const;  // free nodes integrated by the next step
  void wake();

  // Kinematic override (contact-surface deformation): put a node at `position` at rest
  // (velocity zero, so the placement injects no kinetic energy), or with a given velocity.
  // Fixed nodes are not moved.
  void move_node(int node, const Eigen::Vector3d& position);
  void move_node(int node, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity);

  // Internal force (constraints + damping + bindings; no gravity or external force) on each node
  // at the current state; out.size() must be node_count().
  void internal_forces(std::span<Eigen::Vector3d> out) const;
  // Constraint + binding energy, plus the gravity potential -sum m g.x.
  double potential_energy() const;
  double kinetic_energy() const;
  bool finite() const;  // no NaN/Inf in positions or velocities

  // Stable Verlet step at the current state, h = sqrt(d^2 + 4/w^2) - d, with w^2 the largest
  // eigenvalue of M^-1/2 K M^-1/2 (K Gauss-Newton, free nodes) and d the largest damping_s
  // (the damped explicit step is stable iff h^2 w^2 + 2 h d w^2 < 4). The estimate uses power
  // iteration (slightly optimistic: it approaches w^2 from below); the bound uses Gershgorin
  // (guaranteed, conservative).
  double explicit_step_limit_estimate() const;
  double explicit_step_limit_bound() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::tissue
