#pragma once
// Chooses the deformation step by the scene's (or command line's) method name.

#include "hvss/v1/scene.pb.h"
#include "server/deformation/deformation_method.h"

#include <memory>
#include <stdexcept>

namespace hvss::deformation {

// Thrown for a method the build does not implement (yet): the program says so, never runs a stub.
class NotImplemented : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::unique_ptr<DeformationMethod> make_deformation(const v1::Methods& methods);

}  // namespace hvss::deformation
