#include "bench/hvss_bench/scene_variant.h"

#include "common/scene/scene_loader.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <filesystem>

namespace hvss::bench {

const std::vector<std::string>& kidney_resolutions() {
  static const std::vector<std::string> r{"0.25x", "0.5x", "1x", "2x", "4x"};
  return r;
}

v1::Scene apply_variant(const v1::Scene& base, const SceneVariant& v) {
  v1::Scene scene = base;
  for (auto& o : *scene.mutable_objects()) {
    if (!v.resolution.empty() && v.resolution != "1x") {
      const std::filesystem::path mesh(o.mesh());
      o.set_mesh((mesh.parent_path() /
                  (mesh.stem().string() + "_" + v.resolution + mesh.extension().string()))
                     .string());
    }
    if (v.model) {
      o.set_model(*v.model);
      if (*v.model == v1::COROTATIONAL_FEM) {
        // The Teschner constraint scales do not apply to the FEM tier (the loader refuses them).
        o.mutable_material()->clear_distance_scale();
        o.mutable_material()->clear_area_scale();
        o.mutable_material()->clear_volume_scale();
      }
    }
  }
  if (v.deformation) scene.mutable_methods()->set_deformation(*v.deformation);
  if (v.force) scene.mutable_methods()->set_force(*v.force);
  auto& m = *scene.mutable_methods();
  m.set_penalty_stiffness_n_per_m(m.penalty_stiffness_n_per_m() * v.penalty_stiffness_scale);
  auto& timing = *scene.mutable_timing();
  if (v.server_rate_hz > 0) timing.set_server_rate_hz(v.server_rate_hz);
  timing.set_tissue_dt_s(v.tissue_dt_s > 0
                             ? v.tissue_dt_s
                             : std::min(timing.tissue_dt_s(), 1.0 / timing.server_rate_hz()));
  if (v.backtracking_steps > 0) scene.mutable_backtracking()->set_step_amount(v.backtracking_steps);
  // Validated as a scene file would be (mesh paths are absolute already).
  std::string text;
  google::protobuf::TextFormat::PrintToString(scene, &text);
  return scene::parse_scene(text, scene.name() + " (variant " + v.resolution + ")", "/");
}

}  // namespace hvss::bench
