#pragma once
// The paper's insert-spring response force taken literally (Sec. II-C, FORCE_INSERT_SPRING_BALANCE,
// "insert_spring_balance"): the sum of the forces of zero-length springs inserted between the
// tool and the touched tissue (inserted_springs.h), kept by this force method itself and updated
// from each frame by the same rule as the insert-spring deformation's.
//
// The springs' tissue ends are the settings' anchor: balance (the touched points' rest
// positions, what make_force gives) measures k x how far the tool holds the touched points from
// rest, whichever deformation ran; it is not the tissue's reaction, which a tumour riding on its
// bindings makes much smaller (docs/RESULTS.md). The springs are evaluated at the tissue state
// this server step started from (one step of lag). The default insert-spring force reads the
// deformation's own contact instead (contact_spring_force.h).

#include "server/deformation/inserted_springs.h"
#include "server/response/force_method.h"

#include <vector>

namespace hvss::response {

class InsertSpringForce final : public ForceMethod {
 public:
  explicit InsertSpringForce(deformation::InsertSpringSettings settings) : springs_(settings) {}
  std::string_view name() const override { return "insert_spring_balance"; }
  Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                             const tissue::MassPointModel& model) override;
  // The springs' tangent (InsertedSprings::tool_stiffness).
  std::optional<Eigen::Matrix3d> tool_stiffness() const override { return stiffness_; }

  const deformation::InsertedSprings& springs() const { return springs_; }

 private:
  deformation::InsertedSprings springs_;
  std::vector<Eigen::Vector3d> step_start_;  // tissue positions at the start of the next step
  Eigen::Matrix3d stiffness_ = Eigen::Matrix3d::Zero();
};

}  // namespace hvss::response
