#pragma once
// Contact-surface deformation (Spillmann & Teschner 2005, "Contact surface computation for
// coarsely sampled deformable objects") against the rigid sphere tool. The tool is infinitely
// stiff, so the contact surface is the tool's own collision sphere and the tissue takes the whole
// correction; the tissue the tool touches is held on that surface during the tissue sub-steps by
// an implicit stiff spring, whose reaction is the tool force (hold_force()). The rules are stated
// above resolve_onto_tool() and ContactSurfaceDeformation; docs/ARCHITECTURE.md has the design.

#include "server/deformation/contact_frame.h"
#include "server/deformation/deformation_method.h"
#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

#include <span>
#include <vector>

namespace hvss::deformation {

struct ContactSurfaceOptions {
  double margin = 1e-6;     // resolved points end at radius - margin: in contact (m, see below)
  double tolerance = 1e-5;  // accepted remaining penetration of any node or face (m)
  int max_passes = 12;      // node + face passes per resolution
  // Only points deeper than this are moved (m); below 2 margins it is 2 margins (see below).
  double trigger_depth = 0;
  // Stiffness of the hold per node (N/m, see below); 0 disables the hold (placement only).
  double hold_stiffness = 1e5;
  // With the hold, points deeper than this are placed before the sub-steps (m, see below).
  double place_depth = 1e-4;
  // Width of the hold's band outside the contact surface, where its force grows from 0 (m, see
  // hold_law and below).
  double hold_band = 5e-5;
  // A hold that pulled its node into the tool by more than this at the end of the sub-steps is
  // released (N, see below). Not 0: stopping a node that arrives at the contact surface with the
  // speed of the tool's last step takes a small inward load (~m v / h ~ 1e-5 N on the kidney).
  double release_force = 1e-4;
};

// The hold's normal force on a face or node at signed gap g outside the contact surface (g < 0:
// inside), with its stiffness -df/dg: zero beyond the band w, k (w - g)^2 / (2 w) within it, and
// k (w / 2 - g) inside: continuous with its slope, so a face that slides in or out of the band,
// or across the contact surface, changes the force smoothly.
struct HoldLaw {
  double force = 0;      // N, pushing the tissue out of the tool
  double stiffness = 0;  // N/m
};
HoldLaw hold_law(double gap, double stiffness, double band);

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
// nothing is within the sphere's reach). Every surface of frame.surfaces the tool can touch
// (tool_contact) counts, in contact or not.
struct ToolPenetration {
  double node_depth = 0;
  double face_depth = 0;
  double max() const { return node_depth > face_depth ? node_depth : face_depth; }
};
ToolPenetration tool_penetration(const ContactFrame& frame, const tissue::MassPointModel& model);

// Moves the tissue nodes so that nothing penetrates the tool. Runs whether or not the frame has
// contacts: after the tool withdraws, the tissue can spring back into it. Passes until nothing
// penetrates by more than the tolerance (moving a face's vertices can bring a neighbour in):
//   1. every tissue node inside the sphere moves onto it radially: the closest point of the
//      contact surface, the least displacement that resolves the node;
//   2. coarse sampling (Spillmann & Teschner, Sec. 1): a face can cut into the sphere while all
//      its vertices are outside. Its closest point q (barycentric b) is at depth d = R - |q - c|
//      along n = (q - c)/|q - c|; the vertices move by the least-norm correction that carries q
//      onto the sphere, dx_k = b_k d n / sum_j b_j^2 (so sum_k b_k dx_k = d n). With three free
//      vertices this translates the face by d n, which clears it exactly (a convex set translated
//      away from c along its closest-point direction ends at distance |q - c| + d); fixed
//      vertices get weight 0 and the free ones take the correction;
//   3. a moved node keeps its velocity except the part that would carry it back into the tool,
//      v' = v - min(0, v.n) n (an inelastic contact), so placement injects no energy.
// Resolved points end at radius - margin, inside the sphere: the next step's collision detection
// reports every held point as a contact of depth `margin`, so the contact set is the set of points
// the tool holds, stable while the tool rests or slides. (A hair outside, a resting tool would
// have no contact at all and a sliding one only the points it just moved, and the contact set, the
// deformable-model force summed over it and the insert-spring candidates would flicker.) Only
// points deeper than 2 margins are moved, so a held point is not re-placed every step (no
// rounding jitter); a held point the tissue pulls away leaves the contact set on its own.
ContactResolution resolve_onto_tool(const ContactFrame& frame, tissue::MassPointModel& model,
                                    const ContactSurfaceOptions& options = {});

// The hold: placing a node only sets its position, and during the sub-steps the compressed tissue
// would push the placed nodes straight back into the tool, to be placed again (with their
// velocity removed) after them, so the tool's push would never reach the body. The tissue the tool
// touches is therefore held DURING the sub-steps by the constraint force of the contact surface in
// its stiff-spring form, taken implicitly (MassPointModel::set_external_force with stiffness, as
// Baraff & Witkin 1998 enforce contact constraints inside backward Euler). A coarse surface meets
// the tool mostly at face interiors (Spillmann & Teschner's coarse-sampling case), so the hold is
// per face: every face whose closest point q to the centre c lies near the contact surface
// (target = r - margin), n = (q - c)/|q - c|, barycentric b, gap g = |q - c| - target, gets
//     f_k = b_k phi(g_p) n,   K_k = b_k phi'(g_p) n n^T   (vertex k, linearised at g_p),
// phi = hold_law (zero beyond hold_band, smooth within it, a spring of k_hold past the surface):
// a frictionless push along n (held tissue may slide along the tool), lumped by row sums as the
// penalty contact is; a node inside the tool that no such face holds gets the same law.
//   - g_p: backward Euler evaluates the load at the end of the step, so the law is linearised at
//     the gap the face heads for, g minus its approach to the tool over one step at its present
//     speed: a face the tool slides onto, or that follows a withdrawing tool, is held inside the
//     band instead of one step late (and then placed: a jolt).
//   - The band (hold_band, 50 um): the force grows from 0 as a face approaches, so faces enter
//     and leave the contact without a jump; at rest a face carrying F sits sqrt(2 w F / k)
//     inside the band's outer edge, a few tens of um outside the tool: invisible.
//   - k_hold = 1e5 N/m past the surface: ~1e3 x a tissue node's stiffness, which block-Jacobi
//     takes in its 3x3 diagonal blocks.
//   - Unilateral (an active set, the constraint only pushes): a node whose hold pulled it into the
//     tool by more than release_force at the end of the last sub-steps (the tissue was leaving) is
//     not held for one step.
// apply() places only points deeper than place_depth (a tool jump) and then holds; the rest is
// resolved inside the solve. after_tissue_step() reads the hold's reaction (hold_force()) and
// places whatever still penetrates by more than half the tolerance, so the state the client renders
// and the force step reads is within the tolerance. The deformable-model force reads the hold's
// reaction as the internal forces of the held patch (at rest f_int = -f_hold), so at rest the tool
// force equals the load on the fixed support.
class ContactSurfaceDeformation final : public DeformationMethod {
 public:
  explicit ContactSurfaceDeformation(ContactSurfaceOptions options = {}) : options_(options) {}
  std::string_view name() const override { return "contact_surface"; }
  // Resolves, then holds the nodes on the contact surface during the sub-steps (see above).
  void apply(const ContactFrame& frame, tissue::MassPointModel& model,
             ContactLoads& loads) override;
  // Reads the hold's reaction, then resolves again what the sub-steps let sink into the tool.
  void after_tissue_step(const ContactFrame& frame, tissue::MassPointModel& model) override;
  const ContactResolution& last_resolution() const { return last_; }
  const ContactSurfaceOptions& options() const { return options_; }
  // Takes effect from the next apply().
  void set_options(const ContactSurfaceOptions& options) { options_ = options; }
  // Force of the hold on the tool at the end of the last sub-steps, before the final resolution:
  // -(sum of the hold forces on the tissue) (N). Zero without a hold.
  const Eigen::Vector3d& hold_force() const { return hold_force_; }
  // The hold's reaction (hold_force()); no tangent: the hold is ~1e5 N/m per face.
  ContactReaction contact_reaction() const override { return {hold_force_, std::nullopt}; }
  int held_nodes() const { return static_cast<int>(held_.size()); }

 private:
  struct Hold {
    int node;
    Eigen::Vector3d force;      // at the anchor-time position
    Eigen::Matrix3d stiffness;  // -df/dx
    Eigen::Vector3d reference;  // position at which `force` was set
    bool pulled;                // at the end of the sub-steps the hold pulled it into the tool
  };
  void hold(const ContactFrame& frame, tissue::MassPointModel& model, ContactLoads& loads);

  ContactSurfaceOptions options_;
  ContactResolution last_;
  std::vector<Hold> held_;     // this step's holds, one per node
  std::vector<int> slot_;      // per node: index into held_, or -1 (scratch)
  std::vector<int> released_;  // scratch: holds let go this step
  Eigen::Vector3d hold_force_{0, 0, 0};
};

}  // namespace hvss::deformation
