// Tissue benchmarks on the real kidney scene (bench/tissue/real_scene.h,
// docs/PERFORMANCE.md): the implicit Euler step at the server's dt = 2 ms at rest, under a
// held load and under a varying load, with per-step CPU-time median / p99 and CG iterations; the
// pieces of a step; accuracy against a tight-tolerance solve; the explicit (Verlet) limit.

#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <vector>

#include "bench/tissue/real_scene.h"
#include "common/stats/thread_cpu_time.h"

namespace hvss::tissue::bench {
namespace {

constexpr double kDt = 2e-3;           // the scene's tissue_dt_s
constexpr double kPressNewtons = 0.1;  // ~ the penalty force of a 5 mm press at 300 N/m... x3

// Per-step CPU time and CG iterations, reported as counters.
struct StepLog {
  std::vector<double> us;
  long iterations = 0, max_iterations = 0;
  void record(double t, const StepStats& st) {
    us.push_back(t);
    iterations += st.cg_iterations;
    max_iterations = std::max<long>(max_iterations, st.cg_iterations);
  }
  void report(benchmark::State& state, double dt) {
    std::vector<double> s = us;
    std::sort(s.begin(), s.end());
    const auto at = [&](double q) {
      return s.empty() ? 0.0 : s[std::min(s.size() - 1, static_cast<std::size_t>(q * s.size()))];
    };
    state.counters["step_median_us"] = at(0.5);
    state.counters["step_p99_us"] = at(0.99);
    state.counters["cg_iterations"] =
        static_cast<double>(iterations) / static_cast<double>(std::max<std::size_t>(1, us.size()));
    state.counters["cg_iterations_max"] = static_cast<double>(max_iterations);
    // CPU ms per simulated ms from the median step (the mean is BM's own "CPU" column / dt).
    state.counters["cpu_ms_per_sim_ms_median"] = at(0.5) * 1e-3 / (dt * 1e3);
    state.counters["cpu_ms_per_sim_ms"] = benchmark::Counter(
        dt, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  }
};

void step_timed(RealScene& s, StepLog& log) {
  const double t0 = 1e6 * stats::thread_cpu_seconds();
  s.model.step(kDt);
  log.record(1e6 * stats::thread_cpu_seconds() - t0, s.model.last_step_stats());
}

// Load cases of the implicit step. Each repetition builds the scene, brings it to the state to
// be measured, then times 500 steps (1 s simulated).
enum Case { kRest = 0, kHeld = 1, kVarying = 2 };

// Varying: 0 -> 0.1 N -> 0 once per second (smooth), as a tool pressing and releasing.
double varying_force(double t) {
  return kPressNewtons * 0.5 * (1 - std::cos(2 * std::numbers::pi * t));
}

void BM_RealImplicitStep(benchmark::State& state) {
  const auto which = static_cast<Case>(state.range(0));
  // variant 10 + w: the corotational FEM tier (every object) with warm-start order w; 20 + w:
  // the same preconditioned by a lagged sparse Cholesky factor (sparse_factor.h).
  const bool fem = state.range(1) >= 10;
  RealScene s =
      make_real_scene(IntegratorKind::implicit_euler, {}, 6,
                      fem ? std::optional(v1::COROTATIONAL_FEM) : std::optional(v1::MASS_POINT));
  {  // variant: warm-start extrapolation order
    ImplicitSolverOptions o = s.model.solver_options();
    o.warm_start_order = static_cast<int>(state.range(1) % 10);
    if (state.range(1) >= 20)
      o.preconditioner = ImplicitSolverOptions::Preconditioner::sparse_factor;
    s.model.set_solver_options(o);
  }
  double t = 0;
  auto load = [&] {
    if (which == kHeld) press(s, kPressNewtons);
    if (which == kVarying) press(s, varying_force(t));
  };
  // Rest: a few steps; held: the load held 1 s (the body settles: damping 0.01 s); varying:
  // 0.2 s into the cycle, the body moving.
  const double settle = which == kRest ? 0.02 : which == kHeld ? 1.0 : 0.2;
  for (int k = 0; t < settle - 1e-9; t += kDt, ++k) {
    load();
    s.model.step(kDt);
    if (std::getenv("HVSS_TRACE") && k % 25 == 0) {
      double vmax = 0;
      for (auto& v : s.model.velocities()) vmax = std::max(vmax, v.norm());
      const int n0 = s.tool_nodes[0];
      std::fprintf(stderr, "t=%.3f it=%d vmax=%.3g tool_dz_mm=%.4f\n", t,
                   s.model.last_step_stats().cg_iterations, vmax,
                   (s.model.positions()[n0] - s.model.rest_positions()[n0]).z() * 1e3);
    }
  }
  StepLog log;
  for (auto _ : state) {
    load();
    step_timed(s, log);
    t += kDt;
  }
  if (!s.model.finite()) state.SkipWithError("diverged");
  log.report(state, kDt);
  state.counters["nodes"] = s.model.node_count();
}
// variant 0-2: mass points, warm-start order 0-2; 11: corotational FEM, order 1 (the default).
BENCHMARK(BM_RealImplicitStep)
    ->ArgNames({"case", "variant"})  // case 0 rest, 1 held 0.1 N, 2 varying 0..0.1 N
    ->ArgsProduct({{kRest, kHeld, kVarying}, {0, 1, 2, 11, 21}})
    ->Iterations(500)
    ->Unit(benchmark::kMicrosecond);

// Accuracy over 1 s of the varying load: the largest node distance from the same integrator
// solved to 1e-10 (relative, no absolute floor), sampled every 0.1 s; and the largest
// displacement from rest for scale.
void BM_RealAccuracy(benchmark::State& state) {
  auto trajectory = [&](bool reference) {
    RealScene s = make_real_scene(IntegratorKind::implicit_euler);
    if (reference) {
      ImplicitSolverOptions o;
      o.cg_tolerance = 1e-10;
      o.cg_force_floor = 0;
      o.cg_max_iterations = 5000;
      o.sleeping = false;
      s.model.set_solver_options(o);
    }
    std::vector<std::vector<Eigen::Vector3d>> out;
    double t = 0;
    for (int k = 0; k < 500; ++k) {
      press(s, varying_force(t));
      s.model.step(kDt);
      t += kDt;
      if (k % 50 == 49) out.emplace_back(s.model.positions().begin(), s.model.positions().end());
    }
    std::vector<Eigen::Vector3d> rest(s.model.rest_positions().begin(),
                                      s.model.rest_positions().end());
    return std::pair(out, rest);
  };
  double err = 0, disp = 0;
  for (auto _ : state) {
    const auto [test, rest] = trajectory(false);
    const auto [ref, rest2] = trajectory(true);
    for (std::size_t k = 0; k < test.size(); ++k) {
      for (std::size_t i = 0; i < rest.size(); ++i) {
        err = std::max(err, (test[k][i] - ref[k][i]).norm());
        disp = std::max(disp, (ref[k][i] - rest[i]).norm());
      }
    }
  }
  state.counters["error_um"] = err * 1e6;
  state.counters["max_displacement_mm"] = disp * 1e3;
}
BENCHMARK(BM_RealAccuracy)->Iterations(1)->Unit(benchmark::kSecond);

// Largest Verlet dt for which the perturbed real kidney (0.2 mm random displacement, no load)
// stays bounded (finite, energy <= 10x the initial) for min(1 s, 20000 steps), by bisection to
// 2 %, against the power-iteration estimate and the Gershgorin bound. arg: damping_s in 1e-6 s
// (-1: the scene's own 0.01 s).
bool verlet_bounded(double damping, double dt) {
  RealScene s = make_real_scene(IntegratorKind::verlet, damping);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-2e-4, 2e-4);
  for (int i = 0; i < s.model.node_count(); ++i) {
    s.model.move_node(i, s.model.positions()[i] + Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
  const double e0 = s.model.potential_energy();
  const int steps = std::min(20000, static_cast<int>(std::ceil(1.0 / dt)));
  for (int i = 0; i < steps; ++i) {
    s.model.step(dt);
    if (i % 256 == 0 &&
        (!s.model.finite() || s.model.potential_energy() + s.model.kinetic_energy() > 10 * e0)) {
      return false;
    }
  }
  return s.model.finite() && s.model.potential_energy() + s.model.kinetic_energy() <= 10 * e0;
}

void BM_RealExplicitLimit(benchmark::State& state) {
  const double damping = state.range(0) < 0 ? 0.01 : static_cast<double>(state.range(0)) * 1e-6;
  const RealScene s = make_real_scene(IntegratorKind::verlet, damping);
  const double estimate = s.model.explicit_step_limit_estimate();
  const double bound = s.model.explicit_step_limit_bound();
  double measured = 0;
  for (auto _ : state) {
    double lo = 0.5 * bound, hi = 2.0 * estimate;
    while (hi - lo > 0.02 * lo) {
      const double mid = 0.5 * (lo + hi);
      (verlet_bounded(damping, mid) ? lo : hi) = mid;
    }
    measured = lo;
  }
  state.counters["measured_us"] = measured * 1e6;
  state.counters["estimate_us"] = estimate * 1e6;
  state.counters["gershgorin_us"] = bound * 1e6;
  state.counters["damping_s"] = damping;
}
BENCHMARK(BM_RealExplicitLimit)->Arg(-1)->Arg(10)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace hvss::tissue::bench
