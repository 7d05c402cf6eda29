#pragma once
// The one exception type of mesh loading and validation. The message always names the file and,
// where known, the line or element and the reason, e.g. "liver.msh:42: element 17: node 900 out of range".

#include <stdexcept>
#include <string>

namespace hvss::mesh {

class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hvss::mesh
