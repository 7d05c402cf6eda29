#pragma once
// Insert-spring deformation (paper, Sec. II-B, Fig. 3): zero-length springs are inserted between
// the tool and the tissue when they collide (rules in inserted_springs.h); each server step their
// forces act on the tissue nodes as external forces (barycentric split), so the touched points
// follow the tool while pressed and return to balance once the springs are released.
//
// The forces are evaluated once per server step at the state the step starts from (tool at this
// step's target, tissue as the previous step left it) and held over the tissue sub-steps, like the
// penalty deformation. The insert-spring force evaluates the same springs at the same state, so
// with both methods the tool force is exactly minus the sum of the forces put on the tissue.

#include "hvss/v1/scene.pb.h"
#include "server/deformation/deformation_method.h"
#include "server/deformation/inserted_springs.h"
#include "server/deformation/load_record.h"

namespace hvss::deformation {

// The scene's insert-spring parameters (scene.proto Methods), the settings' defaults for fields a
// scene that skipped the loader leaves unset. Shared with the balance-spring force, which sets
// its own anchor.
InsertSpringSettings insert_spring_settings(const v1::Methods& methods);

class InsertSpringDeformation final : public DeformationMethod {
 public:
  // The springs act on the tissue, so their tissue ends are material points whatever
  // settings.anchor says.
  explicit InsertSpringDeformation(InsertSpringSettings settings)
      : springs_(with_material_anchor(settings)) {}
  std::string_view name() const override { return "insert_spring"; }
  void apply(const ContactFrame& frame, tissue::MassPointModel& model,
             ContactLoads& loads) override;
  void after_tissue_step(const ContactFrame& frame, tissue::MassPointModel& model) override;
  // Minus the springs' loads as the nodes felt them at the end of the sub-steps, with the
  // springs' tangent at the step's start (InsertedSprings::tool_stiffness).
  ContactReaction contact_reaction() const override { return {reaction_, stiffness_}; }

  const InsertedSprings& springs() const { return springs_; }
  // Sum of the external forces set by the last apply() (N), for checking action = reaction.
  const Eigen::Vector3d& last_applied_total() const { return last_total_; }

 private:
  static InsertSpringSettings with_material_anchor(InsertSpringSettings s) {
    s.anchor = SpringAnchor::material;
    return s;
  }

  InsertedSprings springs_;
  Eigen::Vector3d last_total_{0, 0, 0};
  LoadRecord applied_;
  Eigen::Vector3d reaction_{0, 0, 0};
  Eigen::Matrix3d stiffness_ = Eigen::Matrix3d::Zero();
};

}  // namespace hvss::deformation
