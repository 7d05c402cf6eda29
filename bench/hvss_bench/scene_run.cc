#include "bench/hvss_bench/scene_run.h"

#include "server/loop/offline_run.h"
#include "server/loop/press_path.h"
#include "server/loop/trajectory.h"
#include "server/scene/scene_meshes.h"
#include "server/scene/tissue_scene.h"

#include <cctype>
#include <stdexcept>

namespace hvss::bench {
namespace {

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

SceneRun run_press_tumour(v1::Scene scene, v1::DeformationMethod deformation,
                          v1::ForceMethod force) {
  scene.mutable_methods()->set_deformation(deformation);
  scene.mutable_methods()->set_force(force);
  auto tissue = scene::build_tissue_scene(scene, scene::load_scene_meshes(scene));
  const auto path = loop::press_tumour_path(tissue);
  loop::Simulation sim(scene, std::move(tissue));
  SceneRun run;
  run.period = sim.period();
  const auto summary = loop::run_offline(
      sim, path, [&run](const loop::StepResult& r, double) { run.steps.push_back(r); });
  run.cpu_ms = summary.cpu_ms;
  run.step_us_median = summary.step_us_median;
  run.step_us_p99 = summary.step_us_p99;
  return run;
}

v1::DeformationMethod deformation_by_name(const std::string& name) {
  v1::DeformationMethod d{};
  if (v1::DeformationMethod_Parse("DEFORMATION_" + upper(name), &d) &&
      d != v1::DEFORMATION_UNSPECIFIED) {
    return d;
  }
  throw std::invalid_argument("unknown deformation method '" + name + "'");
}

v1::ForceMethod force_by_name(const std::string& name) {
  v1::ForceMethod f{};
  if (v1::ForceMethod_Parse("FORCE_" + upper(name), &f) && f != v1::FORCE_UNSPECIFIED) return f;
  throw std::invalid_argument("unknown force method '" + name + "'");
}

}  // namespace hvss::bench
