#include "server/deformation/insert_spring_deformation.h"

namespace hvss::deformation {

InsertSpringSettings insert_spring_settings(const v1::Methods& methods) {
  InsertSpringSettings s;
  if (methods.has_insert_spring_stiffness_n_per_m()) {
    s.stiffness = methods.insert_spring_stiffness_n_per_m();
  }
  if (methods.has_insert_spring_release_distance()) {
    s.release_distance = methods.insert_spring_release_distance();
  }
  if (methods.has_insert_spring_max_springs()) s.max_springs = methods.insert_spring_max_springs();
  return s;
}

void InsertSpringDeformation::apply(const ContactFrame& frame, tissue::MassPointModel& model,
                                    ContactLoads& loads) {
  last_total_.setZero();
  applied_.clear();
  const auto positions = model.positions();
  springs_.update(frame, positions);
  stiffness_ = springs_.tool_stiffness(frame.tool_centre, frame.tool_radius, positions);
  if (springs_.springs().empty()) return;
  // applied_ keeps each load with the position it was set at, so the reaction can be read at the
  // end of the sub-steps as the nodes felt it.
  for (const auto& [node, f] : springs_.node_forces(frame.tool_centre, positions)) {
    loads.add(node, f);
    applied_.add(node, f, Eigen::Matrix3d::Zero(), positions[static_cast<std::size_t>(node)]);
    last_total_ += f;
  }
  // Each spring pulls its material point sum_k b_k x_k with -k (x_point - x_tool): the exact
  // stiffness on the corners is k b b^T (x) I; its row-sum lumping k b_k I per corner bounds it
  // from above (diag(b) - b b^T is PSD for barycentric b), so taking it implicitly stays stable.
  const double k = springs_.settings().stiffness;
  for (const InsertedSpring& s : springs_.springs()) {
    for (int c = 0; c < 3; ++c) {
      const int node = s.nodes[c];
      const Eigen::Matrix3d stiffness = k * s.barycentric[c] * Eigen::Matrix3d::Identity();
      loads.add(node, Eigen::Vector3d::Zero(), stiffness);
      applied_.add(node, Eigen::Vector3d::Zero(), stiffness,
                   positions[static_cast<std::size_t>(node)]);
    }
  }
}

void InsertSpringDeformation::after_tissue_step(const ContactFrame& /*frame*/,
                                                tissue::MassPointModel& model) {
  reaction_ = applied_.reaction(model.positions());
}

}  // namespace hvss::deformation
