#include "client/observe/scene_topology.h"

#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"

#include <algorithm>

namespace hvss::observe {

const ObjectTopology* SceneTopology::find(std::string_view object) const {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const ObjectTopology& o) { return o.name == object; });
  return it == objects.end() ? nullptr : &*it;
}

SceneTopology load_scene_topology(const std::filesystem::path& scene_file) {
  const auto scene = scene::load_scene(scene_file.string());
  auto meshes = scene::load_scene_meshes(scene);
  SceneTopology out;
  out.scene_name = scene.name();
  for (auto& o : meshes.objects) {
    ObjectTopology t;
    t.name = o.name;
    t.rest_positions.reserve(3 * o.mesh.points.size());
    for (const auto& p : o.mesh.points)
      t.rest_positions.insert(t.rest_positions.end(), {p.x(), p.y(), p.z()});
    t.tets = std::move(o.mesh.tets);
    t.surface = std::move(o.surface.triangles);
    out.objects.push_back(std::move(t));
  }
  return out;
}

std::optional<std::string> topology_mismatch(const SceneTopology& topology,
                                             const client::ReceivedMesh& received) {
  const ObjectTopology* t = topology.find(received.object);
  if (!t) {
    return "the server sends object '" + received.object + "', which scene '" +
           topology.scene_name + "' does not have (is --scene the server's scene file?)";
  }
  if (t->rest_positions.size() != received.positions.size()) {
    return "object '" + received.object + "': the server sends " +
           std::to_string(received.vertex_count) + " vertices, scene '" + topology.scene_name +
           "' has " + std::to_string(t->rest_positions.size() / 3) +
           " (is --scene the server's scene file?)";
  }
  return std::nullopt;
}

}  // namespace hvss::observe
