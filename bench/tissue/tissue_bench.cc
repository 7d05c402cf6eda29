// Tissue model benchmarks (docs/PERFORMANCE.md): step costs, CPU per simulated ms at each
// integrator's usable step, and the explicit stability limit measured vs estimated, on the
// kidney-sized scene of kidney_scene.h.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "bench/tissue/assembled_system.h"
#include "bench/tissue/kidney_scene.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/model_builder.h"

namespace hvss::tissue::bench {
namespace {

// Damping used throughout: k_d = 1e-5 s x k. Small enough not to cut the explicit limit much
// (at 1e-3 s it would fall to a few microseconds, see the limit benchmark's argument).
constexpr double kDamping = 1e-5;

MassPointModel make_model(const KidneyScene& s, IntegratorKind kind) {
  return MassPointModel(s.bodies, s.bindings, kind);
}

void perturb(MassPointModel& m, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (int i = 0; i < m.node_count(); ++i) {
    m.move_node(i, m.positions()[i] + Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
}

// Runs the loaded scene for `seconds` of simulated time at step dt.
void run(MassPointModel& m, const KidneyScene& s, double& t, double dt, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < steps; ++i) {
    apply_loads(m, s, t);
    m.step(dt);
    t += dt;
  }
}

void report_per_sim_ms(benchmark::State& state, double dt) {
  // CPU ms per simulated ms: CPU time / (iterations x dt).
  state.counters["cpu_ms_per_sim_ms"] = benchmark::Counter(
      dt, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["dt_us"] = dt * 1e6;
}

// The pieces of an implicit step, on the perturbed scene: the plain force pass (all of a Verlet
// step's work), the implicit linearisation pass (forces + K v + block diagonal + gradient cache),
// one matrix-free system product; and for comparison the assembled alternative
// (assembled_system.h): gradient evaluation + assembly once per step, then one product.
struct Pieces {
  KidneyScene scene = make_kidney_scene(kDamping);
  BuiltModel built = build_model(scene.bodies, scene.bindings);
  LinearisedSystem sys;
  std::vector<Eigen::Vector3d> f, kv, p, y;
  SystemCoefficients coef{1, 2e-3, 4e-6};
  Pieces() {
    const std::size_t n = built.state.position.size();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-5e-4, 5e-4);
    for (auto& x : built.state.position) x += Eigen::Vector3d(u(rng), u(rng), u(rng));
    for (auto& v : built.state.velocity) v = Eigen::Vector3d(u(rng), u(rng), u(rng));
    f.assign(n, Eigen::Vector3d::Zero());
    kv.assign(n, Eigen::Vector3d::Zero());
    p.assign(n, Eigen::Vector3d::Ones());
    y.resize(n);
    linearise();
  }
  void linearise() {
    sys.linearise(built.constraints, built.state.position, built.state.velocity, built.state.mass,
                  built.state.fixed, coef, f, kv);
  }
};

void BM_ForcePass(benchmark::State& state) {
  Pieces s;
  for (auto _ : state) {
    std::fill(s.f.begin(), s.f.end(), Eigen::Vector3d::Zero());
    s.built.constraints.add_forces(s.built.state.position, s.built.state.velocity, s.f);
    benchmark::DoNotOptimize(s.f.data());
  }
  state.counters["constraints"] = static_cast<double>(s.built.constraints.size());
}
BENCHMARK(BM_ForcePass)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_LinearisePass(benchmark::State& state) {
  Pieces s;
  for (auto _ : state) {
    std::fill(s.f.begin(), s.f.end(), Eigen::Vector3d::Zero());
    std::fill(s.kv.begin(), s.kv.end(), Eigen::Vector3d::Zero());
    s.linearise();
    benchmark::DoNotOptimize(s.f.data());
  }
}
BENCHMARK(BM_LinearisePass)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_MatrixFreeProduct(benchmark::State& state) {
  Pieces s;
  for (auto _ : state) {
    s.sys.apply(s.p, s.y);
    benchmark::DoNotOptimize(s.y.data());
  }
}
BENCHMARK(BM_MatrixFreeProduct)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_AssembledAssembly(benchmark::State& state) {
  Pieces s;
  AssembledSystem a(s.built);
  for (auto _ : state) {
    a.assemble(s.built, s.built.state.position, s.coef);
    benchmark::ClobberMemory();
  }
  state.counters["blocks"] = static_cast<double>(a.block_count());
}
BENCHMARK(BM_AssembledAssembly)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_AssembledProduct(benchmark::State& state) {
  Pieces s;
  AssembledSystem a(s.built);
  a.assemble(s.built, s.built.state.position, s.coef);
  // Same result as the matrix-free product (checked here, not timed).
  std::vector<Eigen::Vector3d> ref(s.y.size());
  s.sys.apply(s.p, ref);
  a.multiply(s.p, s.y);
  double err = 0, scale = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    err = std::max(err, (ref[i] - s.y[i]).norm());
    scale = std::max(scale, ref[i].norm());
  }
  if (err > 1e-9 * scale) state.SkipWithError("assembled product differs from matrix-free");
  for (auto _ : state) {
    a.multiply(s.p, s.y);
    benchmark::DoNotOptimize(s.y.data());
  }
}
BENCHMARK(BM_AssembledProduct)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// One Verlet step (cost independent of dt and state).
void BM_VerletStep(benchmark::State& state) {
  const KidneyScene s = make_kidney_scene(kDamping);
  MassPointModel m = make_model(s, IntegratorKind::verlet);
  const double dt = 0.5 * m.explicit_step_limit_bound();
  double t = 0;
  for (auto _ : state) {
    apply_loads(m, s, t);
    m.step(dt);
    t += dt;
  }
  if (!m.finite()) state.SkipWithError("Verlet diverged");
  report_per_sim_ms(state, dt);
  state.counters["nodes"] = m.node_count();
}
BENCHMARK(BM_VerletStep)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

// Verlet at its usable step: arg = percent of the power-iteration estimate.
void BM_VerletPerSimMs(benchmark::State& state) {
  const KidneyScene s = make_kidney_scene(kDamping);
  MassPointModel m = make_model(s, IntegratorKind::verlet);
  const double dt = state.range(0) / 100.0 * m.explicit_step_limit_estimate();
  double t = 0;
  run(m, s, t, dt, 0.05);  // settle the first transient
  for (auto _ : state) {
    apply_loads(m, s, t);
    m.step(dt);
    t += dt;
  }
  if (!m.finite()) state.SkipWithError("Verlet diverged");
  report_per_sim_ms(state, dt);
}
BENCHMARK(BM_VerletPerSimMs)
    ->Arg(90)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// One implicit Euler step; arg 0 = dt in microseconds, arg 1 = CG tolerance exponent (1e-arg).
void BM_ImplicitStep(benchmark::State& state) {
  const KidneyScene s = make_kidney_scene(kDamping);
  MassPointModel m = make_model(s, IntegratorKind::implicit_euler);
  ImplicitSolverOptions o;
  o.cg_tolerance = std::pow(10.0, -static_cast<double>(state.range(1)));
  m.set_solver_options(o);
  const double dt = state.range(0) * 1e-6;
  double t = 0;
  run(m, s, t, dt, 0.2);  // the tool is pressing and the body is moving when timing starts
  long iterations = 0, max_iterations = 0, steps = 0;
  for (auto _ : state) {
    apply_loads(m, s, t);
    m.step(dt);
    t += dt;
    const long it = m.last_step_stats().cg_iterations;
    iterations += it;
    max_iterations = std::max(max_iterations, it);
    ++steps;
  }
  if (!m.finite()) state.SkipWithError("implicit Euler diverged");
  state.counters["cg_iterations"] = static_cast<double>(iterations) / static_cast<double>(steps);
  state.counters["cg_iterations_max"] = static_cast<double>(max_iterations);
  report_per_sim_ms(state, dt);
}
BENCHMARK(BM_ImplicitStep)
    ->Args({2000, 3})
    ->Args({1000, 3})
    ->Args({2000, 2})
    ->Args({2000, 4})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The largest Verlet step that stays bounded for 1 s of the perturbed kidney (0.5 mm random
// displacement, no loads), found by bisection, against the estimates. arg = damping_s in 1e-6 s.
bool bounded_for_one_second(const KidneyScene& s, double dt) {
  MassPointModel m = make_model(s, IntegratorKind::verlet);
  perturb(m, 5e-4, 42);
  const double e0 = m.potential_energy();
  const int steps = static_cast<int>(std::ceil(1.0 / dt));
  for (int i = 0; i < steps; ++i) {
    m.step(dt);
    if (i % 256 == 0 && (!m.finite() || m.potential_energy() + m.kinetic_energy() > 10 * e0)) {
      return false;
    }
  }
  return m.finite() && m.potential_energy() + m.kinetic_energy() <= 10 * e0;
}

void BM_ExplicitLimit(benchmark::State& state) {
  const KidneyScene s = make_kidney_scene(state.range(0) * 1e-6);
  const MassPointModel m = make_model(s, IntegratorKind::verlet);
  const double estimate = m.explicit_step_limit_estimate();
  const double bound = m.explicit_step_limit_bound();
  double measured = 0;
  for (auto _ : state) {
    double lo = 0.5 * bound, hi = 2.0 * estimate;  // lo assumed stable (Gershgorin)
    while (hi - lo > 0.01 * lo) {
      const double mid = 0.5 * (lo + hi);
      (bounded_for_one_second(s, mid) ? lo : hi) = mid;
    }
    measured = lo;
  }
  state.counters["measured_us"] = measured * 1e6;
  state.counters["estimate_us"] = estimate * 1e6;
  state.counters["gershgorin_us"] = bound * 1e6;
}
BENCHMARK(BM_ExplicitLimit)->Arg(10)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

// Accuracy of the usable settings on the loaded scene over 1 s: the largest node distance from a
// reference trajectory, against the largest displacement from rest. arg = CG tolerance exponent;
// reference: the same implicit Euler solved to 1e-10 ("cg_error_mm"), and Verlet at half the
// Gershgorin bound ("vs_verlet_mm", the implicit integrator's own error incl. its damping).
void BM_Accuracy(benchmark::State& state) {
  const KidneyScene s = make_kidney_scene(kDamping);
  auto positions_after = [&](IntegratorKind kind, double dt, double tol) {
    MassPointModel m = make_model(s, kind);
    ImplicitSolverOptions o;
    o.cg_tolerance = tol;
    o.cg_max_iterations = 2000;
    m.set_solver_options(o);
    if (kind == IntegratorKind::verlet)
      dt = 1.0 / std::ceil(1.0 / (0.5 * m.explicit_step_limit_bound()));
    double t = 0;
    std::vector<std::vector<Eigen::Vector3d>> samples;
    for (int k = 0; k < 10; ++k) {
      run(m, s, t, dt, 0.1);
      samples.emplace_back(m.positions().begin(), m.positions().end());
    }
    return std::pair(samples, std::vector<Eigen::Vector3d>(m.rest_positions().begin(),
                                                           m.rest_positions().end()));
  };
  const double tol = std::pow(10.0, -static_cast<double>(state.range(0)));
  double cg_error = 0, verlet_error = 0, displacement = 0;
  for (auto _ : state) {
    const auto [test, rest] = positions_after(IntegratorKind::implicit_euler, 2e-3, tol);
    const auto [ref, rest2] = positions_after(IntegratorKind::implicit_euler, 2e-3, 1e-10);
    const auto [verlet, rest3] = positions_after(IntegratorKind::verlet, 0, 0);
    for (std::size_t k = 0; k < test.size(); ++k) {
      for (std::size_t i = 0; i < rest.size(); ++i) {
        cg_error = std::max(cg_error, (test[k][i] - ref[k][i]).norm());
        verlet_error = std::max(verlet_error, (test[k][i] - verlet[k][i]).norm());
        displacement = std::max(displacement, (verlet[k][i] - rest[i]).norm());
      }
    }
  }
  state.counters["cg_error_mm"] = cg_error * 1e3;
  state.counters["vs_verlet_mm"] = verlet_error * 1e3;
  state.counters["max_displacement_mm"] = displacement * 1e3;
}
BENCHMARK(BM_Accuracy)->Arg(2)->Arg(3)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace hvss::tissue::bench

BENCHMARK_MAIN();
