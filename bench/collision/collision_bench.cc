// Preprocessing-step costs on a paper-sized tissue surface: a geodesic icosphere of
// 20 * 10^2 = 2000 triangles (the paper's kidney has ~1900 points), radius 5 cm, and a 5 mm
// sphere tool. Run with --benchmark_repetitions and read the medians.
//   collision_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true

#include "server/collision/backtracking.h"
#include "server/collision/collision_world.h"
#include "tests/unit/collision/test_meshes.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using Eigen::Vector3d;
using hvss::collision::CollisionWorld;

constexpr double kR = 0.05;
constexpr double kTool = 0.005;

struct Fixture {
  hvss::collision::test::SurfaceMesh mesh =
      hvss::collision::test::icosphere(Vector3d::Zero(), kR, 10);
  CollisionWorld world;
  std::vector<Vector3d> touching;  // tool centres 2 mm deep into the surface
  std::vector<Vector3d> near;      // tool centres within 1.5 cm of the surface, mixed in/out
  Fixture() {
    world.add_surface("icosphere", mesh.points, mesh.triangles);
    std::mt19937 rng(42);
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u(-0.015, 0.015);
    for (int i = 0; i < 256; ++i) {
      const Vector3d dir = Vector3d(g(rng), g(rng), g(rng)).normalized();
      touching.push_back((kR + kTool - 0.002) * dir);
      near.push_back((kR + u(rng)) * dir);
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_SphereContacts(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  std::size_t contacts = 0;
  for (auto _ : state) {
    const auto c = f.world.sphere_contacts(f.touching[i++ % f.touching.size()], kTool);
    contacts += c.size();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["contacts"] =
      benchmark::Counter(static_cast<double>(contacts), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SphereContacts);

void BM_SpherePenetrates(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.world.sphere_penetrates(f.near[i++ % f.near.size()], kTool));
  }
}
BENCHMARK(BM_SpherePenetrates);

void BM_PointInside(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.world.point_inside(0, f.near[i++ % f.near.size()]));
  }
}
BENCHMARK(BM_PointInside);

void BM_UpdateRefit(benchmark::State& state) {
  const Fixture& f = fixture();
  CollisionWorld world;
  world.add_surface("icosphere", f.mesh.points, f.mesh.triangles);
  std::vector<Vector3d> moved = f.mesh.points;
  int frame = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const double phase = 0.01 * ++frame;
    for (std::size_t k = 0; k < moved.size(); ++k) {
      const Vector3d& p = f.mesh.points[k];
      moved[k] = p * (1.0 + 0.02 * std::sin(phase + 40.0 * p.x()));
    }
    state.ResumeTiming();
    world.update(0, moved);
  }
}
BENCHMARK(BM_UpdateRefit);

void BM_Sweep(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const Vector3d& target = f.touching[i++ % f.touching.size()];
    benchmark::DoNotOptimize(f.world.sweep(1.3 * target, target, kTool));
  }
}
BENCHMARK(BM_Sweep);

// A full Algorithm I run with the paper-style settings (stepAmount 10, epsilon 1e-4): the tool
// moved 1 cm from free space to 2 mm deep.
void BM_Backtrack(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto is_inside = [&](const Vector3d& p) { return f.world.sphere_penetrates(p, kTool); };
  std::size_t i = 0;
  for (auto _ : state) {
    const Vector3d& colliding = f.touching[i++ % f.touching.size()];
    const Vector3d last_free = colliding + 0.01 * colliding.normalized();
    benchmark::DoNotOptimize(
        hvss::collision::backtrack(last_free, colliding, is_inside, 10, 1e-4).position);
  }
}
BENCHMARK(BM_Backtrack);

}  // namespace

BENCHMARK_MAIN();
