#pragma once
// Plain descriptions of what a MassPointModel is built from: bodies and the bindings between them.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "common/mesh/tet_mesh.h"
#include "server/tissue/material.h"

namespace hvss::tissue {

// The tier of a body's internal forces: the Teschner et al. 2004 constraints
// (distance, area, volume; material_calibration.h maps (E, nu) to them), or corotational linear
// FEM on the same tetrahedra (corotational_tet.h), which takes (E, nu) as they are.
enum class TissueModelKind { mass_point, corotational_fem };

struct BodySpec {
  std::string name;
  mesh::TetMesh mesh;  // rest configuration, metres
  // Boundary triangles, outward, indices into mesh.points; they carry the area constraints.
  std::vector<mesh::Triangle> surface;
  Material material;
  TissueModelKind model = TissueModelKind::mass_point;
  // Nodes (indices into mesh.points) held at their rest position: boundary conditions.
  std::vector<mesh::Index> fixed_nodes;
};

// A zero-length spring tying node `node` of body `body` to the point sum_i weights[i] * x_i of
// tetrahedron `target_tet` of body `target_body`: energy 1/2 k |x_n - sum_i w_i x_i|^2.
// `stiffness` k is in N/m. Its damping is the bound body's damping_s * k.
struct Binding {
  int body;
  mesh::Index node;
  int target_body;
  mesh::Index target_tet;
  Eigen::Vector4d weights;
  double stiffness;
};

}  // namespace hvss::tissue
