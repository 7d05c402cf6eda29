#include "server/loop/press_path.h"

#include "common/scene/press_path.h"

#include <stdexcept>

namespace hvss::loop {

Eigen::Vector3d top_of(const scene::TissueScene& tissue, const std::string& object) {
  for (const auto& s : tissue.surfaces) {
    if (s.object != object || s.triangles.empty()) continue;
    return scene::highest_point(tissue.model.positions(), s.triangles);
  }
  throw std::runtime_error("the built-in press_tumour path needs an object named '" + object + "'");
}

Trajectory press_tumour_path(const scene::TissueScene& tissue) {
  return press_tumour(tissue.tool.start, top_of(tissue, "tumour"), tissue.tool.radius);
}

}  // namespace hvss::loop
