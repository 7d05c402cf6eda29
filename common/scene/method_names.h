#pragma once
// The names by which the scene's deformation and force-feedback methods are chosen on command
// lines and in reports ("penalty", "contact_surface", ...), one table for every program.

#include "hvss/v1/scene.pb.h"

#include <map>
#include <string>

namespace hvss::scene {

const std::map<std::string, v1::DeformationMethod>& deformation_methods();
const std::map<std::string, v1::ForceMethod>& force_methods();
// Tissue tiers by their short names: "mass_point", "fem" (COROTATIONAL_FEM).
const std::map<std::string, v1::TissueModel>& tissue_models();
const std::string& tissue_model_name(v1::TissueModel model);

// A program's --deformation / --force choice over the scene's: an empty name keeps the scene's;
// a name not in the tables throws std::out_of_range (command lines check membership first).
void override_methods(v1::Scene& scene, const std::string& deformation, const std::string& force);

}  // namespace hvss::scene
