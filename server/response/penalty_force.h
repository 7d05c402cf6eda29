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

 private:
  double stiffness_;
};

}  // namespace hvss::response
