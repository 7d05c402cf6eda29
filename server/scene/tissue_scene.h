#pragma once
// What the server step runs on: the tissue model of every deformable object (one mass-point
// system, bodies concatenated), the collision world over their surfaces, and the tool.

#include "common/mesh/tet_mesh.h"
#include "common/scene/scene_meshes.h"
#include "hvss/v1/scene.pb.h"
#include "server/collision/collision_world.h"
#include "server/scene/surface_table.h"
#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

namespace hvss::scene {

struct ToolShape {
  double radius = 0;  // collision sphere (m)
  Eigen::Vector3d start{0, 0, 0};
  mesh::TetMesh mesh;  // centred at the origin, for display and contact surfaces
};

struct TissueScene {
  tissue::MassPointModel model;
  collision::CollisionWorld world;
  SurfaceTable surfaces;  // by collision surface id
  ToolShape tool;
};

// Builds the simulation of a validated scene from its loaded meshes, with the step budget of an
// offline run (step_budget_s(scene, false)).
TissueScene build_tissue_scene(const v1::Scene& scene, const SceneMeshes& meshes);

// Sets the model's step budget to step_budget_s(scene, real_time) (scene_loader.h).
void apply_step_budget(TissueScene& tissue, const v1::Scene& scene, bool real_time);

}  // namespace hvss::scene
