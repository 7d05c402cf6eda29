#pragma once
// The names by which the scene's deformation and force-feedback methods are chosen on command
// lines and in reports ("penalty", "contact_surface", ...), one table for every program.

#include "hvss/v1/scene.pb.h"

#include <map>
#include <string>

namespace hvss::scene {

const std::map<std::string, v1::DeformationMethod>& deformation_methods();
const std::map<std::string, v1::ForceMethod>& force_methods();

}  // namespace hvss::scene
