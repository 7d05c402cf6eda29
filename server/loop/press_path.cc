#include "server/loop/press_path.h"

#include <stdexcept>

namespace hvss::loop {

Eigen::Vector3d top_of(const scene::TissueScene& tissue, const std::string& object) {
  const auto positions = tissue.model.positions();
  for (const auto& s : tissue.surfaces) {
    if (s.object != object || s.triangles.empty()) continue;
    Eigen::Vector3d top = positions[s.triangles.front()[0]];
    for (const auto& t : s.triangles) {
      for (auto v : t) {
        if (positions[v].z() > top.z()) top = positions[v];
      }
    }
    return top;
  }
  throw std::runtime_error("the built-in press_tumour path needs an object named '" + object + "'");
}

Trajectory press_tumour_path(const scene::TissueScene& tissue) {
  return press_tumour(tissue.tool.start, top_of(tissue, "tumour"), tissue.tool.radius);
}

}  // namespace hvss::loop
