#pragma once
// The built-in press_tumour path of a built scene, for the server's offline run and tests: the
// same path as common/scene/press_path.h derives from the meshes alone for hvss-client (the
// simulation's node positions equal the meshes' at rest), so both processes follow exactly the
// same path for the same scene file.

#include "server/loop/trajectory.h"
#include "server/scene/tissue_scene.h"

#include <Eigen/Core>

#include <string>

namespace hvss::loop {

// The highest (max z) surface node of `object` in the model's current positions. Throws
// std::runtime_error when the scene has no surface of that name.
Eigen::Vector3d top_of(const scene::TissueScene& tissue, const std::string& object);

// press_tumour(tool start, top_of(tissue, "tumour"), tool radius).
Trajectory press_tumour_path(const scene::TissueScene& tissue);

}  // namespace hvss::loop
