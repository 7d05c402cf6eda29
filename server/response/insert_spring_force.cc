#include "server/response/insert_spring_force.h"

#include <algorithm>

namespace hvss::response {

Eigen::Vector3d InsertSpringForce::tool_force(const deformation::ContactFrame& frame,
                                              const tissue::MassPointModel& model) {
  const std::span<const Eigen::Vector3d> state =
      step_start_.empty() ? model.rest_positions() : std::span<const Eigen::Vector3d>(step_start_);
  springs_.update(frame, state, model.rest_positions());
  const Eigen::Vector3d f = springs_.tool_force(frame.tool_centre, state);
  // Local stiffness (header): sticking springs k I, slipping ones k (I - t t^T / |t|^2).
  const auto& settings = springs_.settings();
  const double k = settings.stiffness;
  stiffness_.setZero();
  for (const deformation::InsertedSpring& s : springs_.springs()) {
    const Eigen::Vector3d tissue = springs_.tissue_point(s, state);
    const Eigen::Vector3d fallback =
        s.rest_normal.norm() > 0 ? Eigen::Vector3d(-s.rest_normal) : Eigen::Vector3d(0, 0, -1);
    const Eigen::Vector3d t = deformation::InsertedSprings::tool_point(s, frame.tool_centre) -
                              deformation::InsertedSprings::frictionless_tool_point(
                                  tissue, frame.tool_centre, frame.tool_radius, fallback);
    const double depth = std::max(0.0, frame.tool_radius - (tissue - frame.tool_centre).norm());
    const double cap = std::min(settings.release_distance, settings.friction * depth);
    Eigen::Matrix3d ks = k * Eigen::Matrix3d::Identity();
    if (t.norm() > 1e-12 && t.norm() >= cap * (1 - 1e-6)) {
      ks -= k * t * t.transpose() / t.squaredNorm();
    }
    stiffness_ += ks;
  }
  const auto now = model.positions();
  step_start_.assign(now.begin(), now.end());
  return f;
}

}  // namespace hvss::response
