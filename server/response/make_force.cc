#include "server/response/make_force.h"

#include "server/deformation/make_deformation.h"
#include "server/response/penalty_force.h"

namespace hvss::response {

std::unique_ptr<ForceMethod> make_force(const v1::Methods& methods) {
  using deformation::NotImplemented;
  switch (methods.force()) {
    case v1::FORCE_PENALTY:
      return std::make_unique<PenaltyForce>(methods.penalty_stiffness_n_per_m());
    case v1::FORCE_DEFORMABLE_MODEL:
      throw NotImplemented("force method 'deformable_model' is not implemented yet (issue #3)");
    case v1::FORCE_INSERT_SPRING:
      throw NotImplemented("force method 'insert_spring' is not implemented yet (issue #3)");
    default:
      throw NotImplemented("unknown force method " + std::to_string(methods.force()));
  }
}

}  // namespace hvss::response
