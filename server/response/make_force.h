#pragma once
// Chooses the force-feedback step by the scene's (or command line's) method name.

#include "hvss/v1/scene.pb.h"
#include "server/response/force_method.h"

#include <memory>

namespace hvss::response {

// Throws deformation::NotImplemented for a method this build does not implement (yet).
std::unique_ptr<ForceMethod> make_force(const v1::Methods& methods);

}  // namespace hvss::response
