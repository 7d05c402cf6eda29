#include "common/scene/method_names.h"

#include <stdexcept>

namespace hvss::scene {

const std::map<std::string, v1::DeformationMethod>& deformation_methods() {
  static const std::map<std::string, v1::DeformationMethod> names{
      {"penalty", v1::DEFORMATION_PENALTY},
      {"contact_surface", v1::DEFORMATION_CONTACT_SURFACE},
      {"insert_spring", v1::DEFORMATION_INSERT_SPRING}};
  return names;
}

const std::map<std::string, v1::ForceMethod>& force_methods() {
  static const std::map<std::string, v1::ForceMethod> names{
      {"penalty", v1::FORCE_PENALTY},
      {"deformable_model", v1::FORCE_DEFORMABLE_MODEL},
      {"insert_spring", v1::FORCE_INSERT_SPRING},
      {"insert_spring_balance", v1::FORCE_INSERT_SPRING_BALANCE}};
  return names;
}

const std::map<std::string, v1::TissueModel>& tissue_models() {
  static const std::map<std::string, v1::TissueModel> names{{"mass_point", v1::MASS_POINT},
                                                            {"fem", v1::COROTATIONAL_FEM}};
  return names;
}

const std::string& tissue_model_name(v1::TissueModel model) {
  for (const auto& [name, value] : tissue_models()) {
    if (value == model) return name;
  }
  throw std::out_of_range("tissue model without a name: " + v1::TissueModel_Name(model));
}

void override_methods(v1::Scene& scene, const std::string& deformation, const std::string& force) {
  if (!deformation.empty()) {
    scene.mutable_methods()->set_deformation(deformation_methods().at(deformation));
  }
  if (!force.empty()) scene.mutable_methods()->set_force(force_methods().at(force));
}

}  // namespace hvss::scene
