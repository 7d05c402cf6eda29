#include "server/deformation/make_deformation.h"

#include "server/deformation/contact_surface.h"
#include "server/deformation/insert_spring_deformation.h"
#include "server/deformation/penalty_deformation.h"

namespace hvss::deformation {

std::unique_ptr<DeformationMethod> make_deformation(const v1::Methods& methods) {
  switch (methods.deformation()) {
    case v1::DEFORMATION_PENALTY:
      return std::make_unique<PenaltyDeformation>(methods.penalty_stiffness_n_per_m());
    case v1::DEFORMATION_CONTACT_SURFACE:
      // With its hold whatever force method follows: the deformation step does not depend on
      // how the force is measured after it.
      return std::make_unique<ContactSurfaceDeformation>();
    case v1::DEFORMATION_INSERT_SPRING:
      return std::make_unique<InsertSpringDeformation>(insert_spring_settings(methods));
    default:
      throw NotImplemented("unknown deformation method " + std::to_string(methods.deformation()));
  }
}

}  // namespace hvss::deformation
