#pragma once
// The meshes of a validated scene, loaded, scaled to metres and with their boundary surfaces.
// Enough for --describe and for the client's hand path and observers; the server builds its
// simulation from it (server/scene/tissue_scene.h).

#include "common/mesh/boundary_surface.h"
#include "common/mesh/mesh_loader.h"
#include "hvss/v1/scene.pb.h"

#include <string>
#include <vector>

namespace hvss::scene {

struct MeshedObject {
  std::string name;
  mesh::TetMesh mesh;  // in metres
  mesh::BoundarySurface surface;
  mesh::LoadReport report;
};

struct SceneMeshes {
  std::vector<MeshedObject> objects;  // in scene order
  MeshedObject tool;
};

// Loads every mesh the scene names. Throws SceneError naming the object when a mesh fails to load
// or its surface is not closed and consistently oriented (collision's inside test needs that).
// Pinched vertices are split where the parts meet at a point and kept where they cannot be
// (mesh/pinched_vertices.h); both are logged as warnings and kept in the object's report.
SceneMeshes load_scene_meshes(const v1::Scene& scene);

}  // namespace hvss::scene
