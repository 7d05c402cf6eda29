#pragma once
// Deformable-model response force (paper, Sec. II-C: "calculates internal force of each mass point,
// and then sums them up to get the collision area's response force").
//
// Collision area: the model nodes of this step's contact triangles (each node once; fixed nodes
// left out, the support carries their load). Force on the tool: F = sum over that area of the
// internal forces (constraints + bindings + damping, MassPointModel::internal_forces) at the
// tissue state after this step's tissue sub-steps.
//
// Sign and meaning: at a free node m a = f_int + f_ext, so at static equilibrium the contact must
// push with f_ext = -f_int; the tissue pushes back on the tool with -f_ext = +f_int. Pressing
// compresses the tissue under the tool, whose internal forces then point out of the tissue, and
// so does F: it is the tissue's reaction on the tool, equal to the applied contact force at
// equilibrium, whatever deformation method applied it (forces or moved nodes). Away from
// equilibrium it also carries the inertia of the area (m a), which is why the paper measures it
// as the least smooth of the three forces (Table III).
//
// Why not the one-ring of the contact nodes as well: at equilibrium every node without an
// external force has f_int = 0, so adding neighbours changes nothing there; it only adds their
// inertial noise. The contact triangles' nodes are the nodes the penalty and insert-spring
// deformations load (all of them when the springs sit on triangles still in contact).
// Gravity is not an internal force and is not included (the scenes run without it).

#include "server/response/force_method.h"

#include <vector>

namespace hvss::response {

class DeformableModelForce final : public ForceMethod {
 public:
  std::string_view name() const override { return "deformable_model"; }
  Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                             const tissue::MassPointModel& model) override;

 private:
  std::vector<Eigen::Vector3d> internal_;  // scratch, node_count()
  std::vector<char> in_area_;              // scratch, node_count()
  std::vector<int> area_;
};

}  // namespace hvss::response
