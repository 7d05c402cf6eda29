#pragma once
// Contact-surface deformation (Spillmann & Teschner 2005, "Contact surface computation for
// coarsely sampled deformable objects"), for our rigid sphere tool.
//
// Spillmann & Teschner place a contact surface inside the intersection volume of two deformable
// objects, between their surfaces, and move the penetrating points of both sides onto it; where it
// lies between the two is set by the objects' relative stiffness, so each side takes its share of
// the penetration. Our tool is rigid (infinitely stiff): its share is zero, the contact surface
// coincides with the tool's own surface (the sphere of the collision radius; the rendered tool
// mesh is inscribed in it, so clearing the sphere also clears the rendered tool), and the tissue
// takes the whole correction:
//   1. every tissue node inside the sphere is moved onto it radially — for a sphere the closest
//      point of the contact surface, i.e. the least displacement that resolves the node;
//   2. coarse sampling (their Sec. 1, the reason for the paper): a face can still cut into the
//      sphere while all its vertices are outside. Its closest point q (barycentric b) is at depth
//      d = R - |q - c| along n = (q - c)/|q - c|; the vertices move by the least-norm correction
//      that carries q onto the sphere, dx_k = b_k d n / sum_j b_j^2 (sum_k b_k dx_k = d n). With
//      all three vertices free this translates the face by d n, which clears it exactly (a convex
//      set translated away from c along its closest-point direction ends at distance |q-c| + d).
//      Fixed vertices get weight 0 and the free ones take the correction.
//   3. a node moved by a correction keeps its velocity except the part that would carry it back
//      into the tool, v' = v - min(0, v·n) n (an inelastic contact with the tool), so the
//      kinematic placement neither injects energy nor drives the node back in on the next step.
// Nodes and faces are passed over until nothing penetrates by more than the tolerance: moving a
// face's vertices can bring a neighbouring face in.
//
// Where the resolved points end: ON the contact surface means touching it, and a touching point
// must stay in the contact set. The resolved position is therefore the sphere radius MINUS a small
// margin (1 um, a tenth of the tolerance): the collision detector of the next step reports every
// held point as a contact of depth `margin`, so the contact set is the set of points the tool
// holds, stable from step to step while the tool rests or slides. (Issue #3: with the points a
// hair OUTSIDE the sphere, a resting tool had no contact at all and a sliding one only the points
// it had just moved into, so the contact set, the deformable-model force summed over it and the
// insert-spring candidates flickered between "everything" and "nothing": 18.7 N spikes.) Only
// points deeper than 2 margins are moved, so a held point is not re-placed every step (no
// rounding jitter) and nothing penetrates by more than 2 um, well inside the tolerance; a held
// point the tissue pulls away from the tool leaves the contact set on its own (unilateral).
//
// Internal forces: the resolved nodes are displaced into the tissue, the tissue is compressed and
// its internal forces push them back towards the tool during the tissue sub-steps (there is no
// constraint API in MassPointModel to hold them). after_tissue_step() therefore resolves again
// after the sub-steps, so the state the client renders and the force step reads has no
// penetration; the compression the tissue keeps is what the deformable-model force reads.

#include "server/deformation/contact_frame.h"
#include "server/deformation/deformation_method.h"
#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

#include <span>

namespace hvss::deformation {

struct ContactSurfaceOptions {
  double margin = 1e-6;     // resolved points end at radius - margin: in contact (m, see above)
  double tolerance = 1e-5;  // accepted remaining penetration of any node or face (m)
  int max_passes = 12;      // node + face passes per resolution
};

struct ContactResolution {
  int passes = 0;
  int node_moves = 0;         // radial node projections (a node may move in several passes)
  int face_moves = 0;         // face corrections
  int blocked_faces = 0;      // overlapping faces whose vertices are all fixed: left as they are
  double max_node_depth = 0;  // remaining after the resolution: deepest node into the sphere (m)
  double max_face_depth = 0;  // remaining: deepest face into the sphere (m)
};

// Deepest penetration into the tool sphere of any node of the tissue bodies (node_depth) and of any
// face of the tissue surfaces (face_depth), at the model's positions; negative when clear (-R when
// nothing is within the sphere's reach). All surfaces of frame.surfaces count, in contact or not.
struct ToolPenetration {
  double node_depth = 0;
  double face_depth = 0;
  double max() const { return node_depth > face_depth ? node_depth : face_depth; }
};
ToolPenetration tool_penetration(const ContactFrame& frame, const tissue::MassPointModel& model);

// Moves the tissue nodes so that nothing penetrates the tool (steps 1-3 above). Runs whether or
// not the frame has contacts: after the tool withdraws, the tissue can spring back into it.
ContactResolution resolve_onto_tool(const ContactFrame& frame, tissue::MassPointModel& model,
                                    const ContactSurfaceOptions& options = {});

class ContactSurfaceDeformation final : public DeformationMethod {
 public:
  explicit ContactSurfaceDeformation(ContactSurfaceOptions options = {}) : options_(options) {}
  std::string_view name() const override { return "contact_surface"; }
  // Clears any external forces (the method works by placement, not forces) and resolves.
  void apply(const ContactFrame& frame, tissue::MassPointModel& model) override;
  // Resolves again what the tissue sub-steps pushed back into the tool.
  void after_tissue_step(const ContactFrame& frame, tissue::MassPointModel& model) override;
  const ContactResolution& last_resolution() const { return last_; }

 private:
  ContactSurfaceOptions options_;
  ContactResolution last_;
};

}  // namespace hvss::deformation
