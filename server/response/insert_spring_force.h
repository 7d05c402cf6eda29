#pragma once
// Insert-spring response force (paper, Sec. II-C): the force on the tool is the sum of the forces
// of the zero-length springs inserted between the tool and the tissue (inserted_springs.h).
// It keeps its own springs, so it works with any deformation method (see InsertSpringForce).

#include "server/deformation/inserted_springs.h"
#include "server/response/force_method.h"

#include <vector>

namespace hvss::response {

// The paper's system pairs this force with the contact-surface deformation, so it must not depend
// on the deformation inserting springs: it keeps its own InsertedSprings, updated from each frame
// by the same rule, and the scene's methods choose the tissue end (insert_spring_settings):
//   - with the insert-spring deformation, material points. The force then updates and evaluates
//     its springs at the tissue state this server step started from (the positions it saw at the
//     end of the previous step; the rest positions before the first step), which is exactly the
//     state the deformation used for this step: the two spring sets are identical and the tool
//     force is exactly minus the sum of the forces put on the tissue (action = reaction). The
//     cost is one step (1/server rate) of lag behind the tissue, the lag the tissue has behind
//     those forces anyway.
//   - with any other deformation, balance points (the touched material points' rest positions,
//     fixed): a contact-surface deformation keeps the tissue on the tool's surface, where a
//     material tissue end would travel with the tool end and measure nothing. The force is then
//     k * (how far the tool holds each touched point away from its balance position), pointing
//     back out of the tissue, released when the tool returns past those points. Springs slip
//     by sliding their tool end and start facing their balance point (inserted_springs.h), so
//     the normal force holds over a stroke (figures: docs/RESULTS.md).
class InsertSpringForce final : public ForceMethod {
 public:
  explicit InsertSpringForce(deformation::InsertSpringSettings settings) : springs_(settings) {}
  std::string_view name() const override { return "insert_spring"; }
  Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                             const tissue::MassPointModel& model) override;
  // F = -k sum_i (c + r_i - x_t,i): the tool ends move rigidly with the tool, so a sticking
  // spring adds k I. A spring at its slip cap (|t| = L, inserted_springs.h) slides its tool end
  // with the tool along its tangential offset t: no stiffness along t, k across it, so it adds
  // k (I - t t^T / |t|^2).
  std::optional<Eigen::Matrix3d> tool_stiffness() const override { return stiffness_; }

  const deformation::InsertedSprings& springs() const { return springs_; }

 private:
  deformation::InsertedSprings springs_;
  std::vector<Eigen::Vector3d> step_start_;  // tissue positions at the start of the next step
  Eigen::Matrix3d stiffness_ = Eigen::Matrix3d::Zero();
};

}  // namespace hvss::response
