// The figure that matters for real time: CPU time of the whole server step (detect + backtrack +
// deformation + tissue + refit + force) on the paper's kidney scene, per simulated millisecond.
//
//   build/bin/server_step_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// *_Pressed times steps with the tool pressed 5 mm into the tumour (the costly case), *_Free
// with the tool in the air; Penalty = penalty + penalty, Paper = contact surface + insert spring.
// Counter cpu_ms_per_sim_ms = CPU time per iteration / server period; <= 1 means real time on one
// core.

#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"
#include "server/scene/tissue_scene.h"

#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <optional>

namespace {

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

void run(benchmark::State& state, const std::string& deformation, const std::string& force,
         bool pressed) {
  spdlog::set_level(spdlog::level::warn);
  auto scene = hvss::scene::load_scene(kScene);
  hvss::v1::DeformationMethod d{};
  hvss::v1::ForceMethod f{};
  if (!hvss::v1::DeformationMethod_Parse("DEFORMATION_" + deformation, &d) ||
      !hvss::v1::ForceMethod_Parse("FORCE_" + force, &f)) {
    state.SkipWithError("unknown method name");
    return;
  }
  scene.mutable_methods()->set_deformation(d);
  scene.mutable_methods()->set_force(f);
  auto tissue = hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
  const auto path = hvss::loop::press_tumour_path(tissue);
  hvss::loop::Simulation sim(scene, std::move(tissue));
  // Walk the path to the pressed pose (t = 2.3 s) or stay at the start.
  const double hold = pressed ? 2.3 : 0.0;
  while (sim.time() < hold) sim.step(path.position(sim.time() + sim.period()));
  const Eigen::Vector3d at = path.position(hold);
  for (auto _ : state) benchmark::DoNotOptimize(sim.step(at));
  state.counters["period_ms"] = 1e3 * sim.period();
}

void BM_ServerStep_Penalty_Pressed(benchmark::State& s) { run(s, "PENALTY", "PENALTY", true); }
void BM_ServerStep_Penalty_Free(benchmark::State& s) { run(s, "PENALTY", "PENALTY", false); }
// The paper's pair, the scene's default.
void BM_ServerStep_Paper_Pressed(benchmark::State& s) {
  run(s, "CONTACT_SURFACE", "INSERT_SPRING", true);
}

}  // namespace

BENCHMARK(BM_ServerStep_Penalty_Pressed)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_ServerStep_Penalty_Free)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_ServerStep_Paper_Pressed)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK_MAIN();
