#pragma once
// The built-in press_tumour path of a scene, from its meshes alone: hvss-client's simulated hand
// (networked) and hvss-server's offline run follow exactly this path for the same scene file
// (server/loop/press_path.h builds it from the simulation's own node positions, which equal the
// meshes' at rest; tests/unit/scene/press_path_test.cc checks both agree).

#include "common/mesh/tet_mesh.h"
#include "common/scene/scene_meshes.h"
#include "common/scene/trajectory.h"
#include "hvss/v1/scene.pb.h"

#include <Eigen/Core>

#include <span>
#include <string>

namespace hvss::scene {

// The highest (max z) vertex of `triangles` over `positions`. Throws std::invalid_argument for
// no triangles.
Eigen::Vector3d highest_point(std::span<const Eigen::Vector3d> positions,
                              std::span<const mesh::Triangle> triangles);

// press_tumour(the scene's tool start, the highest point of the object named "tumour", the tool
// radius). Throws std::runtime_error when the scene has no object of that name.
Trajectory press_tumour_path(const v1::Scene& scene, const SceneMeshes& meshes);

}  // namespace hvss::scene
