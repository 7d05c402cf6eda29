#pragma once
// Errors in a scene file: the message names the file and the field path (or line:column) and why.

#include <stdexcept>

namespace hvss::scene {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hvss::scene
