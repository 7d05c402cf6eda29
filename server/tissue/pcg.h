#pragma once
// Preconditioned conjugate gradients (Hestenes-Stiefel; preconditioned form as in
// Shewchuk, "An introduction to the conjugate gradient method without the agonizing pain",
// B3) on vectors of 3-vectors, for the symmetric positive definite Euler system.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "server/tissue/active_set.h"

namespace hvss::tissue {

struct CgResult {
  int iterations = 0;
  double relative_residual = 0;  // |b - A x| / |b| at exit
  bool converged = true;
  bool out_of_time = false;  // stopped by the deadline before converging
};

// A time limit of a solve: after each product past min_iterations, stop once clock() >= at.
// An empty clock is no limit (the solve never reads a clock).
struct CgDeadline {
  const std::function<double()>* clock = nullptr;
  double at = 0;
  int min_iterations = 1;
  bool expired(int iterations) const {
    return clock != nullptr && iterations >= min_iterations && (*clock)() >= at;
  }
};

struct CgWorkspace {
  std::vector<Eigen::Vector3d> r, z, p, q;
  void resize(std::size_t n) {
    r.resize(n);
    z.resize(n);
    p.resize(n);
    q.resize(n);
  }
};

namespace detail {
inline double dot(std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b,
                  IndexList nodes) {
  double s = 0;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto i = static_cast<std::size_t>(nodes[k]);
    s += a[i].dot(b[i]);
  }
  return s;
}
}  // namespace detail

// Solves A x = b from the initial guess in x. `apply(p, y)` computes y = A p; `precondition(r, z)`
// computes z = B^-1 r for a symmetric positive definite B ~ A (zero rows for nodes removed from
// the system, whose entries of b and x must be zero). Stops when |r| <= max(tolerance |b|,
// absolute) or after max_iterations products. If |b| itself is within that (a scene at rest),
// returns x = 0 without a product. If the initial guess is worse than zero (|r0| > |b|), starts
// from zero instead. The vector work visits only `nodes` (default all; region sleeping: the awake
// nodes): b, x and every product and preconditioned vector must be zero elsewhere. `deadline`
// stops it early with the current iterate (result.out_of_time); ws.z then holds B^-1 r of the
// residual left, an estimate of the error still in x.
// Flattened like the linearisation (linearised_system.cc): the vector loops inline Eigen's kernels.
template <class Apply, class Precondition>
[[gnu::flatten]] CgResult solve_pcg(Apply&& apply, Precondition&& precondition,
                                    std::span<const Eigen::Vector3d> b,
                                    std::span<Eigen::Vector3d> x, double tolerance,
                                    int max_iterations, CgWorkspace& ws, double absolute = 0,
                                    std::optional<IndexList> visit = std::nullopt,
                                    const CgDeadline& deadline = {}) {
  const std::size_t n = b.size();
  const IndexList nodes = visit.value_or(IndexList::all(n));
  ws.resize(n);
  // apply() reads p everywhere: outside `nodes` it must be zero (the set changes between solves).
  ws.p.assign(n, Eigen::Vector3d::Zero());
  CgResult result;
  const double b_norm = std::sqrt(detail::dot(b, b, nodes));
  const double target = std::max(tolerance * b_norm, absolute);
  if (b_norm == 0 || b_norm <= target) {
    for (std::size_t k = 0; k < nodes.size(); ++k) x[static_cast<std::size_t>(nodes[k])].setZero();
    result.relative_residual = b_norm == 0 ? 0 : 1;
    return result;
  }
  apply(std::span<const Eigen::Vector3d>(x.data(), n), std::span<Eigen::Vector3d>(ws.q));
  auto each = [&](auto&& body) {
    for (std::size_t k = 0; k < nodes.size(); ++k) body(static_cast<std::size_t>(nodes[k]));
  };
  each([&](std::size_t i) { ws.r[i] = b[i] - ws.q[i]; });
  double r_norm = std::sqrt(detail::dot(ws.r, ws.r, nodes));
  if (r_norm > b_norm) {
    each([&](std::size_t i) {
      x[i].setZero();
      ws.r[i] = b[i];
    });
    r_norm = b_norm;
  }
  precondition(std::span<const Eigen::Vector3d>(ws.r), std::span<Eigen::Vector3d>(ws.z));
  each([&](std::size_t i) { ws.p[i] = ws.z[i]; });
  double rz = detail::dot(ws.r, ws.z, nodes);
  int it = 0;
  while (r_norm > target && it < max_iterations) {
    apply(std::span<const Eigen::Vector3d>(ws.p), std::span<Eigen::Vector3d>(ws.q));
    ++it;
    const double pq = detail::dot(ws.p, ws.q, nodes);
    if (!(pq > 0)) break;  // lost positive definiteness (or NaN): keep the current iterate
    const double alpha = rz / pq;
    double rr = 0;
    each([&](std::size_t i) {
      x[i] += alpha * ws.p[i];
      ws.r[i] -= alpha * ws.q[i];
      rr += ws.r[i].squaredNorm();
    });
    precondition(std::span<const Eigen::Vector3d>(ws.r), std::span<Eigen::Vector3d>(ws.z));
    const double rz_new = detail::dot(ws.r, ws.z, nodes);
    r_norm = std::sqrt(rr);
    const double beta = rz_new / rz;
    rz = rz_new;
    each([&](std::size_t i) { ws.p[i] = ws.z[i] + beta * ws.p[i]; });
    if (r_norm > target && deadline.expired(it)) {
      result.out_of_time = true;
      break;
    }
  }
  result.iterations = it;
  result.relative_residual = r_norm / b_norm;
  result.converged = r_norm <= target;
  return result;
}

}  // namespace hvss::tissue
