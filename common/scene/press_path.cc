#include "common/scene/press_path.h"

#include <stdexcept>

namespace hvss::scene {

Eigen::Vector3d highest_point(std::span<const Eigen::Vector3d> positions,
                              std::span<const mesh::Triangle> triangles) {
  if (triangles.empty()) throw std::invalid_argument("highest_point: no triangles");
  Eigen::Vector3d top = positions[static_cast<std::size_t>(triangles.front()[0])];
  for (const auto& t : triangles) {
    for (const auto v : t) {
      const Eigen::Vector3d& p = positions[static_cast<std::size_t>(v)];
      if (p.z() > top.z()) top = p;
    }
  }
  return top;
}

Trajectory press_tumour_path(const v1::Scene& scene, const SceneMeshes& meshes) {
  for (const auto& o : meshes.objects) {
    if (o.name != "tumour" || o.surface.triangles.empty()) continue;
    const auto& s = scene.tool().start();
    return press_tumour({s.x(), s.y(), s.z()}, highest_point(o.mesh.points, o.surface.triangles),
                        scene.tool().radius());
  }
  throw std::runtime_error("the built-in press_tumour path needs an object named 'tumour'");
}

}  // namespace hvss::scene
