#pragma once
// A scene changed along the axes of the speed/accuracy experiments (pareto, reference, scaling):
// mesh resolution, tissue tier, methods, server rate and tissue step, backtracking steps. The
// result goes through the scene loader's validation again, so a variant is exactly as valid as a
// scene file with those values.

#include "hvss/v1/scene.pb.h"

#include <optional>
#include <string>
#include <vector>

namespace hvss::bench {

struct SceneVariant {
  // Every deformable object's mesh NAME.msh is replaced by its resampled sibling
  // NAME_<resolution>.msh in the same folder (scenes/meshes/kidney_2x.msh, tumour_2x.msh: made by
  // scenes/generate_meshes.sh). "1x" (or empty) keeps the scene's meshes.
  std::string resolution = "1x";
  std::optional<v1::TissueModel> model;  // every deformable object's tier
  std::optional<v1::DeformationMethod> deformation;
  std::optional<v1::ForceMethod> force;
  double server_rate_hz = 0;  // 0: the scene's
  // 0: the scene's tissue step, or the server period if that is shorter (one sub-step per step).
  double tissue_dt_s = 0;
  int backtracking_steps = 0;          // Algorithm I's bisection steps; 0: the scene's
  double penalty_stiffness_scale = 1;  // multiplies methods.penalty_stiffness_n_per_m
};

// The resolutions with meshes in scenes/meshes (about 1/4 .. 4 x the paper's tetrahedra).
const std::vector<std::string>& kidney_resolutions();

// Throws scene::SceneError (the field and why) when the variant is not a valid scene, e.g. a
// resolution with no resampled mesh file or a rate below 250 Hz.
v1::Scene apply_variant(const v1::Scene& scene, const SceneVariant& variant);

}  // namespace hvss::bench
