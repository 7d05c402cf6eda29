#include "server/deformation/make_deformation.h"

#include "server/deformation/contact_surface.h"
#include "server/deformation/insert_spring_deformation.h"
#include "server/deformation/penalty_deformation.h"

namespace hvss::deformation {

std::unique_ptr<DeformationMethod> make_deformation(const v1::Methods& methods) {
  switch (methods.deformation()) {
    case v1::DEFORMATION_PENALTY:
      return std::make_unique<PenaltyDeformation>(methods.penalty_stiffness_n_per_m());
    case v1::DEFORMATION_CONTACT_SURFACE: {
      // The contact surface holds the touched tissue during the sub-steps (contact_surface.h), so
      // the tool's load reaches the body and the deformable-model force equals the support's
      // load. Not with the insert-spring force: its balance-anchored springs measure the tool
      // against the rest positions of the touched triangles, which assumes the tissue under the
      // tool stays near rest; once the load moves the tumour (it rides on its binding springs),
      // the touched triangles' balance points are shallower and the normal force of the paper's
      // pair fell to 0 half-way through the press_tumour stroke (docs/RESULTS.md). That pair keeps
      // a placement-only contact surface until the insert-spring force is anchored on the
      // deformed tissue.
      ContactSurfaceOptions options;
      if (methods.force() == v1::FORCE_INSERT_SPRING) {
        options.hold_stiffness = 0;
        options.hold_band = 0;
      }
      return std::make_unique<ContactSurfaceDeformation>(options);
    }
    case v1::DEFORMATION_INSERT_SPRING:
      return std::make_unique<InsertSpringDeformation>(insert_spring_settings(methods));
    default:
      throw NotImplemented("unknown deformation method " + std::to_string(methods.deformation()));
  }
}

}  // namespace hvss::deformation
