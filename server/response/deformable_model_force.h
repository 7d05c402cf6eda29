#pragma once
// Deformable-model response force (paper, Sec. II-C: "calculates internal force of each mass point,
// and then sums them up to get the collision area's response force").
// Summed over the whole contact patch at the state after the sub-steps: the tissue's reaction
// on the tool (see DeformableModelForce).

#include "server/response/force_method.h"

#include <vector>

namespace hvss::response {

// Collision area: the model nodes (each once; fixed nodes left out, the support carries their
// load) of every surface triangle in contact with the tool, taken from two places:
//   - this step's contacts (the preprocessing, at the state the step started from): the nodes
//     the penalty and insert-spring deformations load;
//   - the triangles that touch the tool sphere (radius + kAreaBand) at the state after this
//     step's tissue sub-steps and the deformation's after_tissue_step, the state whose internal
//     forces are summed: the nodes the contact-surface deformation holds on the tool, including
//     those the tool slid onto during the step.
// Why both, and why not the contacts alone: a placement method moves the points during the
// step, so the step-start contacts are a different, partial set of the points held at the end.
// The internal forces between neighbouring held points are large and cancel in the sum only if
// the sum covers all of them; a partial set keeps one-sided halves, and a set that changes from
// step to step makes the force spike. Summing over the whole contact patch makes F the net force
// the patch transmits (its internal forces cancel pairwise), continuous as points enter and leave
// (they do so at the patch border, with small forces).
// Force on the tool: F = sum over that area of the internal forces (constraints + bindings +
// damping, MassPointModel::internal_forces) at the tissue state after this step.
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
class DeformableModelForce final : public ForceMethod {
 public:
  // How far outside the tool sphere a triangle still counts as touching it (m): the contact
  // surface holds the faces within its hold band (ContactSurfaceOptions::hold_band, 50 um) of the
  // tool, so all the faces that carry its hold force are in the area; the penalty and
  // insert-spring deformations let the points in. Well below an edge (~2.5 mm): not the
  // neighbours.
  static constexpr double kAreaBand = 5e-5;

  std::string_view name() const override { return "deformable_model"; }
  Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                             const tissue::MassPointModel& model) override;
  // None: with the tissue held fixed, F (internal forces at the tissue state) does not depend
  // on the tool at all, so the frozen-state tangent is 0, which would render a contact with no
  // stiffness. The stiffness the user should feel is the tissue's quasi-static compliance seen
  // through the contact (a Schur complement of the whole stiffness matrix), not available from
  // one force evaluation; the server's secant estimate over the tool's motion measures exactly
  // that, so it is used instead (tool_stiffness() = nullopt).

 private:
  std::vector<Eigen::Vector3d> internal_;  // scratch, node_count()
  std::vector<char> in_area_;              // scratch, node_count()
  std::vector<int> area_;
};

}  // namespace hvss::response
