#pragma once
// Penalty response force: k·d·n on the tool from this step's contacts (penalty_contact.h).

#include "server/response/force_method.h"

namespace hvss::response {

class PenaltyForce final : public ForceMethod {
 public:
  explicit PenaltyForce(double stiffness) : stiffness_(stiffness) {}
  std::string_view name() const override { return "penalty"; }
  Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                             const tissue::MassPointModel& model) override;
  // -dF/dx by central differences of penalty_contact over the tool centre (+-kDifferenceStep per
  // axis, tissue frozen: 6 more evaluations of the contact model per step, on the contact set
  // only). Not the sum of PenaltyContact::node_stiffness: that is each node's own tangent
  // (k r r^T, what the tissue's implicit solve needs), but Heidelberger's depths of the nodes
  // inside the tool are propagated from the border points, so they do not move one for one with
  // the tool: on the test block (tool 1 mm in) the sum gave 4.7 kN/m along the press where the
  // force changes by 1.8 kN/m (tests/unit/methods_contact/tool_stiffness_test.cc). The
  // difference is also not symmetric (the depth field is not a gradient); the feedback model
  // symmetrises and projects it.
  std::optional<Eigen::Matrix3d> tool_stiffness() const override { return stiffness_matrix_; }
  static constexpr double kDifferenceStep = 1e-7;  // m: far below the mesh and any depth

 private:
  double stiffness_;
  Eigen::Matrix3d stiffness_matrix_ = Eigen::Matrix3d::Zero();
};

}  // namespace hvss::response
