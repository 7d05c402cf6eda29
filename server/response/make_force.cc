#include "server/response/make_force.h"

#include "server/deformation/insert_spring_deformation.h"
#include "server/deformation/make_deformation.h"
#include "server/response/contact_spring_force.h"
#include "server/response/deformable_model_force.h"
#include "server/response/insert_spring_force.h"
#include "server/response/penalty_force.h"

namespace hvss::response {

std::unique_ptr<ForceMethod> make_force(const v1::Methods& methods) {
  using deformation::NotImplemented;
  switch (methods.force()) {
    case v1::FORCE_PENALTY:
      return std::make_unique<PenaltyForce>(methods.penalty_stiffness_n_per_m());
    case v1::FORCE_DEFORMABLE_MODEL:
      return std::make_unique<DeformableModelForce>();
    case v1::FORCE_INSERT_SPRING:
      return std::make_unique<ContactSpringForce>();
    case v1::FORCE_INSERT_SPRING_BALANCE: {
      auto settings = deformation::insert_spring_settings(methods);
      settings.anchor = deformation::SpringAnchor::balance;
      return std::make_unique<InsertSpringForce>(settings);
    }
    default:
      throw NotImplemented("unknown force method " + std::to_string(methods.force()));
  }
}

}  // namespace hvss::response
