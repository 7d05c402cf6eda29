#pragma once
// What the wire does not carry: the connectivity of every deformable object. MeshKeyframe holds
// positions only (proto/hvss/v1/wire.proto: "Topology is not sent: it comes from the scene file
// named in SessionStatus"), so an observer that writes meshes loads the same scene file as the
// server: its objects' tetrahedra, their outward boundary triangles, and their rest positions
// (for the displacement field). Vertex order is the mesh file's, which is the order the server's
// tissue model and its keyframes use (server/scene/tissue_scene.cc takes the mesh as loaded).

#include "client/network/mesh_receiver.h"
#include "common/mesh/tet_mesh.h"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hvss::observe {

struct ObjectTopology {
  std::string name;
  std::vector<double> rest_positions;  // x0 y0 z0 x1 ..., m (scene scale applied)
  std::vector<mesh::Tet> tets;
  std::vector<mesh::Triangle> surface;  // outward, counter-clockwise seen from outside
};

struct SceneTopology {
  std::string scene_name;  // Scene.name, what SessionStatus.scene says
  std::vector<ObjectTopology> objects;

  const ObjectTopology* find(std::string_view object) const;
};

// Loads and validates the scene file and its meshes (server/scene/scene_meshes.h). Throws
// SceneError / MeshError naming the file and the problem.
SceneTopology load_scene_topology(const std::filesystem::path& scene_file);

// Why `received` cannot be written with this topology (no such object, another vertex count:
// a different scene file than the server's), or nullopt when it fits.
std::optional<std::string> topology_mismatch(const SceneTopology& topology,
                                             const client::ReceivedMesh& received);

}  // namespace hvss::observe
