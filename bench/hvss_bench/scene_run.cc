#include "bench/hvss_bench/scene_run.h"

#include "common/scene/scene_meshes.h"
#include "common/stats/thread_cpu_time.h"
#include "server/loop/press_path.h"
#include "server/loop/trajectory.h"
#include "server/scene/tissue_scene.h"
#include "server/session/offline_run.h"

#include <chrono>
#include <cmath>

namespace hvss::bench {

SceneRun run_press_tumour(v1::Scene scene, v1::DeformationMethod deformation,
                          v1::ForceMethod force) {
  scene.mutable_methods()->set_deformation(deformation);
  scene.mutable_methods()->set_force(force);
  auto tissue = scene::build_tissue_scene(scene, scene::load_scene_meshes(scene));
  const auto path = loop::press_tumour_path(tissue);
  loop::Simulation sim(scene, std::move(tissue));
  SceneRun run;
  run.period = sim.period();
  const auto summary = session::run_offline(
      sim, scene, path, [&run](const loop::StepResult& r, double) { run.steps.push_back(r); });
  run.cpu_ms = summary.cpu_ms;
  run.step_us_median = summary.step_us_median;
  run.step_us_p99 = summary.step_us_p99;
  return run;
}

TimedRun run_timed(loop::Simulation& sim, const loop::Trajectory& path, double end_s) {
  TimedRun run;
  run.period = sim.period();
  const double end = end_s > 0 ? std::min(end_s, path.duration()) : path.duration();
  const auto steps = static_cast<std::size_t>(std::ceil(end / sim.period() - 1e-9));
  run.steps.reserve(steps);
  run.wall_us.reserve(steps);
  run.cpu_us.reserve(steps);
  for (std::size_t i = 0; i < steps; ++i) {
    const Eigen::Vector3d target = path.position(static_cast<double>(i + 1) * sim.period());
    const double cpu0 = stats::thread_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    run.steps.push_back(sim.step(target));
    const auto t1 = std::chrono::steady_clock::now();
    run.cpu_us.push_back(1e6 * (stats::thread_cpu_seconds() - cpu0));
    run.wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  return run;
}

TimedRun run_press_tumour_timed(const v1::Scene& scene) {
  const auto meshes = scene::load_scene_meshes(scene);
  int nodes = 0, tetrahedra = 0;
  for (const auto& o : meshes.objects) {
    nodes += static_cast<int>(o.mesh.points.size());
    tetrahedra += static_cast<int>(o.mesh.tets.size());
  }
  auto tissue = scene::build_tissue_scene(scene, meshes);
  const auto path = loop::press_tumour_path(tissue);
  loop::Simulation sim(scene, std::move(tissue));
  const double cpu0 = stats::thread_cpu_seconds();
  TimedRun run = run_timed(sim, path);
  run.cpu_s = stats::thread_cpu_seconds() - cpu0;
  run.nodes = nodes;
  run.tetrahedra = tetrahedra;
  return run;
}

}  // namespace hvss::bench
