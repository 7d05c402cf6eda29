#include "server/scene/scene_meshes.h"

#include "common/mesh/mesh_error.h"
#include "server/scene/scene_error.h"

#include <spdlog/spdlog.h>

namespace hvss::scene {
namespace {

MeshedObject load_object(const std::string& name, const std::string& file, double scale) {
  MeshedObject out;
  out.name = name;
  try {
    auto loaded = mesh::load_mesh(file);
    out.mesh = std::move(loaded.mesh);
    out.report = std::move(loaded.report);
  } catch (const mesh::MeshError& e) {
    throw SceneError("object '" + name + "': " + e.what());
  }
  for (auto& p : out.mesh.points) p *= scale;
  out.surface = mesh::extract_boundary(out.mesh);
  if (!out.surface.closed || !out.surface.manifold) {
    throw SceneError("object '" + name + "' (" + file +
                     "): surface is not closed and manifold: " + out.surface.problem);
  }
  for (const auto& w : out.report.warnings) spdlog::warn("{}: {}", name, w);
  return out;
}

}  // namespace

SceneMeshes load_scene_meshes(const v1::Scene& scene) {
  SceneMeshes out;
  for (const auto& o : scene.objects()) {
    out.objects.push_back(load_object(o.name(), o.mesh(), o.mesh_scale()));
  }
  out.tool = load_object(scene.tool().name(), scene.tool().mesh(), scene.tool().mesh_scale());
  return out;
}

}  // namespace hvss::scene
