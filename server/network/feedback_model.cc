#include "server/network/feedback_model.h"

#include <Eigen/Core>

namespace hvss::network {
namespace {

void set(v1::Vec3& v, const Eigen::Vector3d& x) {
  v.set_x(x.x());
  v.set_y(x.y());
  v.set_z(x.z());
}

}  // namespace

void fill_contact_model(const loop::StepResult& step, double stiffness_n_per_m,
                        double tool_radius_m, v1::LocalContactModel& out) {
  const double magnitude = step.force.norm();
  // Below a micro-newton the direction is noise: treat as no contact.
  const bool valid = step.contact && magnitude > 1e-6;
  out.set_valid(valid);
  // Always 9 entries (the wire check accepts 0 or 9); the buffer is reused.
  if (out.stiffness_size() != 9) {
    out.clear_stiffness();
    for (int i = 0; i < 9; ++i) out.add_stiffness(0.0);
  }
  set(*out.mutable_reference_position(), step.tool);
  set(*out.mutable_reference_force(), valid ? step.force : Eigen::Vector3d::Zero());
  if (!valid) {
    set(*out.mutable_normal(), Eigen::Vector3d::Zero());
    set(*out.mutable_contact_point(), step.tool);
    for (int i = 0; i < 9; ++i) out.set_stiffness(i, 0.0);
    return;
  }
  const Eigen::Vector3d n = step.force / magnitude;
  set(*out.mutable_normal(), n);
  set(*out.mutable_contact_point(), step.tool - n * (tool_radius_m - step.penetration));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.set_stiffness(3 * r + c, -stiffness_n_per_m * n[r] * n[c]);
  }
}

}  // namespace hvss::network
