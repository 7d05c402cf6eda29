#pragma once
// Ties one object to another (the tumour to the kidney): every node of `bound` that lies inside a
// tetrahedron of `target`, or within `max_distance` of one, gets a zero-length spring to the
// barycentric point of that tetrahedron.

#include "common/mesh/tet_mesh.h"
#include "server/tissue/mass_point_model.h"

#include <vector>

namespace hvss::scene {

struct BindingRequest {
  int bound_body = 0;
  int target_body = 0;
  double max_distance = 0;  // m
  double stiffness = 0;     // N/m
};

std::vector<tissue::Binding> find_bindings(const mesh::TetMesh& bound, const mesh::TetMesh& target,
                                           const BindingRequest& request);

}  // namespace hvss::scene
