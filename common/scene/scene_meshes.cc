#include "common/scene/scene_meshes.h"

#include "common/mesh/mesh_error.h"
#include "common/mesh/pinched_vertices.h"
#include "common/scene/scene_error.h"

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
  // Parts meeting at a single point get a node each (pinched_vertices.h): the file is a mesh
  // made elsewhere, and the repair is reported, not silent.
  const mesh::PinchRepair repair = mesh::split_pinched_vertices(out.mesh);
  if (!repair.split.empty()) {
    out.report.warnings.push_back(
        std::to_string(repair.split.size()) + " vertices where parts of the mesh meet at a point " +
        "were split (" + std::to_string(repair.added_points) + " points added; pieces joined by " +
        "shared points " + std::to_string(repair.pieces_before) + " -> " +
        std::to_string(repair.pieces_after) + ")");
  }
  out.surface = mesh::extract_boundary(out.mesh);
  if (!out.surface.watertight) {
    throw SceneError("object '" + name + "' (" + file +
                     "): surface is not closed and consistently oriented: " + out.surface.problem);
  }
  if (out.surface.pinched_vertices > 0) {
    // Surface sheets meeting at a vertex whose tetrahedra stay face-connected around it: no split
    // separates them. The surface is still closed and oriented, so the inside test (ray parity,
    // winding number) and the contacts (per triangle) hold there.
    out.report.warnings.push_back(
        std::to_string(out.surface.pinched_vertices) +
        " vertices join two surface sheets through connected tetrahedra and are kept as they are");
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
