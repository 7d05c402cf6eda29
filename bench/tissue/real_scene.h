#pragma once
// The real kidney scene (scenes/kidney_tumor.pbtxt) built exactly as the server builds it
// (hvss_scene: load_scene + load_scene_meshes + build_tissue_scene): kidney 1832 points / 6389
// tets, tumour 211 / 610 bound to it, hilum fixed, E = 10 / 30 kPa, damping_s = 0.01 s, no
// gravity. Loads mimic the tool: a force on the tumour-surface nodes nearest its top.

#include <Eigen/Core>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/scene/tissue_scene.h"
#include "server/tissue/mass_point_model.h"

#ifndef HVSS_SOURCE_DIR
#error "HVSS_SOURCE_DIR must point at the source tree (bench/tissue/CMakeLists.txt)"
#endif

namespace hvss::tissue::bench {

struct RealScene {
  MassPointModel model;
  std::vector<int> tool_nodes;  // the ~6 tumour-surface nodes nearest the tumour top
};

// Top of the tumour (sphere r = 9 mm at (25, 5, 13.12) mm), where the tool presses.
inline const Eigen::Vector3d kTumourTop{0.025, 0.005, 0.02212};

// damping_s: override of every object's damping (nullopt: the scene's 0.01 s); model: the
// tissue tier of every object (nullopt: the scene's, MASS_POINT).
inline RealScene make_real_scene(IntegratorKind kind, std::optional<double> damping_s = {},
                                 int tool_node_count = 6,
                                 std::optional<v1::TissueModel> model = {}) {
  v1::Scene scene = scene::load_scene(HVSS_SOURCE_DIR "/scenes/kidney_tumor.pbtxt");
  for (int i = 0; i < scene.objects_size(); ++i) {
    if (damping_s) scene.mutable_objects(i)->mutable_material()->set_damping_s(*damping_s);
    if (model) scene.mutable_objects(i)->set_model(*model);
  }
  scene.set_integrator(kind == IntegratorKind::verlet ? v1::VERLET : v1::IMPLICIT_EULER);
  const scene::SceneMeshes meshes = scene::load_scene_meshes(scene);
  scene::TissueScene built = scene::build_tissue_scene(scene, meshes);
  RealScene out{std::move(built.model), {}};
  // Surface nodes of the tumour (surface table: global indices), nearest the top first.
  std::vector<int> surface;
  for (const auto& s : built.surfaces) {
    if (s.object != "tumour") continue;
    for (const auto& t : s.triangles) {
      for (auto v : t) surface.push_back(static_cast<int>(v));
    }
  }
  std::sort(surface.begin(), surface.end());
  surface.erase(std::unique(surface.begin(), surface.end()), surface.end());
  const auto x = out.model.positions();
  std::sort(surface.begin(), surface.end(), [&](int a, int b) {
    return (x[a] - kTumourTop).squaredNorm() < (x[b] - kTumourTop).squaredNorm();
  });
  surface.resize(std::min<std::size_t>(surface.size(), tool_node_count));
  out.tool_nodes = std::move(surface);
  return out;
}

// A total force `newtons` along -z shared by the tool nodes.
inline void press(RealScene& s, double newtons) {
  for (int n : s.tool_nodes) {
    s.model.set_external_force(n, {0, 0, -newtons / static_cast<double>(s.tool_nodes.size())});
  }
}

}  // namespace hvss::tissue::bench
