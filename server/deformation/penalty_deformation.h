#pragma once
// Penalty-force deformation (Teschner et al. 2004, penalty response): the touched tissue nodes
// receive the reaction of the penalty force as external forces for this server step.

#include "server/deformation/deformation_method.h"
#include "server/deformation/load_record.h"

namespace hvss::deformation {

class PenaltyDeformation final : public DeformationMethod {
 public:
  explicit PenaltyDeformation(double stiffness) : stiffness_(stiffness) {}
  std::string_view name() const override { return "penalty"; }
  void apply(const ContactFrame& frame, tissue::MassPointModel& model,
             ContactLoads& loads) override;
  void after_tissue_step(const ContactFrame& frame, tissue::MassPointModel& model) override;
  // Minus the penalty loads as the nodes felt them at the end of the sub-steps.
  ContactReaction contact_reaction() const override { return {reaction_, std::nullopt}; }

 private:
  double stiffness_;
  LoadRecord applied_;
  Eigen::Vector3d reaction_{0, 0, 0};
};

}  // namespace hvss::deformation
