#pragma once
// The springs of the insert-spring approach (paper, Sec. II-B and Fig. 3; Sec. II-C): zero-length
// springs inserted between the tool and the tissue when they collide. Shared by the insert-spring
// deformation (which applies the springs' forces to the tissue) and the insert-spring force (which
// sums them on the tool); each keeps its own instance, updated from the same frames by the same
// deterministic rule, so with both methods the two sets are identical (action = reaction).
// The spring and its insertion, removal and slip rules are stated above InsertedSprings.

#include "server/deformation/contact_frame.h"

#include <Eigen/Core>

#include <array>
#include <span>
#include <utility>
#include <vector>

namespace hvss::deformation {

enum class SpringAnchor { material, balance };

struct InsertSpringSettings {
  double stiffness = 20;            // k of EACH spring (N/m)
  double release_distance = 0.001;  // m (see the removal and slip rules)
  // A 5 mm sphere pressed 5 mm into the kidney scene's tumour holds ~60 surface triangles; a cap
  // below that drops springs by the contacts' order, i.e. in steps as that order changes.
  int max_springs = 256;
  double first_contact_tolerance = 0.02;  // fraction of the radius; Algorithm I stops at epsilon
  SpringAnchor anchor = SpringAnchor::material;
  // Coulomb coefficient of the slip rule: tangential stretch <= friction x depth. 0.3 is of the
  // order measured for instruments on wet soft tissue; 0 makes the tool frictionless.
  double friction = 0.3;
};

struct InsertedSpring {
  int surface = 0;
  int triangle = 0;
  std::array<int, 3> nodes{0, 0, 0};     // model nodes of the triangle
  Eigen::Vector3d barycentric{0, 0, 0};  // tissue end on that triangle
  Eigen::Vector3d tool_offset{0, 0, 0};  // tool end = tool centre + tool_offset
  Eigen::Vector3d balance{0, 0, 0};      // the material point's rest position (m)
  Eigen::Vector3d rest_normal{0, 0, 0};  // the triangle's outward unit normal at rest
};

struct SpringUpdate {
  int inserted = 0;
  int removed = 0;
  int slipped = 0;  // kept springs whose tool end slid this update
};

// A spring joins the tool to the tissue:
//   tool end    x_s = c + r: the tool centre c plus a tool-local offset r fixed at insertion, so
//               the tool end moves rigidly with the tool (the paper's tool is a sphere that
//               translates).
//   tissue end  x_t, by the anchor mode:
//     material:        the material point sum_k b_k x_{n_k} (barycentric point b of a surface
//                      triangle with nodes n_k); it moves with the tissue. The insert-spring
//                      deformation needs this one: it is the point the spring's force acts on.
//     balance:         the material point's rest position sum_k b_k X_{n_k}, fixed in space: the
//                      "balance position" the paper's springs return the points to. A placement
//                      deformation (contact surface) keeps the tissue on the tool's surface, so a
//                      material tissue end would travel with the tool end and the spring would
//                      measure nothing; this one measures how far the tool holds the touched
//                      tissue away from balance, whatever deformation method runs, and it keeps
//                      doing so when a spring slips and is re-anchored on deformed tissue.
// Stretch s = x_s - x_t; force on the tool -k s, on the tissue point +k s (split b_k over its
// nodes). Zero rest length: the tissue point is drawn to the tool end, so once the tool stops the
// points settle where the collision is resolved, and they return to balance when the springs go.
// s.n < 0 (n the tissue's outward normal) means the tissue point is inside the tool relative to the
// tool end: the spring pushes the tissue (compressive); s.n > 0 means it would pull (adhesive).
//
// The tool end a spring would have if the tool were frictionless: the point of the tool sphere
// nearest its tissue end x_t, e*(x_t) = c + radius (x_t - c)/|x_t - c|. With the tool end there
// the stretch is purely radial, s = (radius - |x_t - c|) u (u = (x_t - c)/|x_t - c|): the spring
// measures how deep its tissue end lies inside the tool, and pushes the tool straight out.
//
// Insertion (per update, after the removals and slips; at most one spring per (surface,
// triangle), at most max_springs in all, contacts taken nearest first as the collision world
// orders them):
//   - first contact (frame.first_contact = c0, Algorithm I): a contact triangle the tool touched
//     at c0 (closest point q with |q - c0| <= radius (1 + first_contact_tolerance)) gets its
//     spring at q, tool end on the sphere at c0 facing q: r = radius (q - c0)/|q - c0|. The
//     stretch at insertion is then the tool's motion since first contact, c - c0, so the spring
//     holds on to where the tool first touched (Algorithm I's purpose).
//   - any other contact triangle not holding a spring (newly touched while in contact, or the
//     tool started inside): spring at the contact point p, tool end at e*(x_t). For the material
//     anchor x_t = p and e* = c - radius n (n the outward contact normal): the spring starts by
//     pushing p out of the tool. For the balance anchor e* faces the balance point, whichever way
//     the deformation has moved the material point: the spring starts by measuring how deep the
//     balance point is inside the tool, with no tangential stretch (a tool end facing the
//     displaced material point would give a point the contact surface pushed ahead of a sliding
//     tool a tangential stretch beyond the release distance at insertion, so it would get no
//     spring and the normal force would collapse during the stroke).
// Removal (per update), with n the outward normal of the spring's triangle (current for
// material, at rest for balance) and s_n = s.n its outward stretch:
//   - released: s_n > 0 (the spring would pull the tissue towards the withdrawing tool: adhesion)
//     and the tissue end is no longer inside the tool sphere, |x_t - c| >= radius. This is the
//     paper's "collision released": points then return to balance on their own.
//   - pulled off: s_n > release_distance, even with the tissue end still inside the sphere.
// Slip (per update, kept springs): when the tool slides, its end moves away from e*(x_t). The
// tangential offset t = x_s - e*(x_t) is capped at L = min(release_distance, friction * depth),
// depth = radius - |x_t - c| (>= 0): beyond it the tool end slides along the tool surface,
// x_s <- e* + (L/|t|) t re-projected onto the sphere. That is Coulomb friction on the spring (the
// tangential force k|t| is at most friction x the normal push k depth, and at most k x release
// distance), and stick-slip without removal: the spring keeps its normal stretch while it slips,
// so the normal force stays continuous during a stroke (removing a slipped spring and inserting a
// new one would lose and regain the force in steps). As the tissue end leaves the tool, depth -> 0
// and so does the tangential pull: releases carry no tangential jump either.
// A candidate spring is inserted only if the removal rule would keep it (a balance point outside
// the tool gets no spring, instead of one that goes again in the next step).
// All of this depends only on the frame and the node positions passed in, so two instances fed
// the same sequence agree exactly.

class InsertedSprings {
 public:
  explicit InsertedSprings(InsertSpringSettings settings) : settings_(settings) {}

  // Removal, then insertion, for this step's frame (frame.surfaces must be set) at the tissue
  // state `positions` (the model's global nodes); `rest` (the model's rest positions) is needed
  // for the balance anchor and may be left empty for the material one.
  SpringUpdate update(const ContactFrame& frame, std::span<const Eigen::Vector3d> positions,
                      std::span<const Eigen::Vector3d> rest = {});
  void clear() { springs_.clear(); }

  std::span<const InsertedSpring> springs() const { return springs_; }
  const InsertSpringSettings& settings() const { return settings_; }

  // The tool-sphere point nearest a tissue end (e* above).
  static Eigen::Vector3d frictionless_tool_point(const Eigen::Vector3d& tissue,
                                                 const Eigen::Vector3d& tool_centre,
                                                 double tool_radius,
                                                 const Eigen::Vector3d& fallback);
  // The tissue end by the anchor mode, and the material point itself.
  Eigen::Vector3d tissue_point(const InsertedSpring& s,
                               std::span<const Eigen::Vector3d> positions) const {
    return settings_.anchor == SpringAnchor::material ? material_point(s, positions) : s.balance;
  }
  static Eigen::Vector3d material_point(const InsertedSpring& s,
                                        std::span<const Eigen::Vector3d> positions);
  static Eigen::Vector3d tool_point(const InsertedSpring& s, const Eigen::Vector3d& tool_centre) {
    return tool_centre + s.tool_offset;
  }
  // s = tool end - tissue end.
  Eigen::Vector3d stretch(const InsertedSpring& s, const Eigen::Vector3d& tool_centre,
                          std::span<const Eigen::Vector3d> positions) const {
    return tool_point(s, tool_centre) - tissue_point(s, positions);
  }

  // Sum of the spring forces on the tool: -k sum_i s_i.
  Eigen::Vector3d tool_force(const Eigen::Vector3d& tool_centre,
                             std::span<const Eigen::Vector3d> positions) const;
  // -dF/dc of tool_force with the tissue held fixed (N/m): the tool ends move rigidly with the
  // tool, so a sticking spring adds k I; a spring at its slip cap (|t| = L above) slides its tool
  // end along its tangential offset t: no stiffness along t, k across it, k (I - t t^T / |t|^2).
  Eigen::Matrix3d tool_stiffness(const Eigen::Vector3d& tool_centre, double tool_radius,
                                 std::span<const Eigen::Vector3d> positions) const;
  // The reactions on the tissue nodes, +k s_i split by the barycentric weights (one entry per
  // spring and triangle corner); they sum to exactly -tool_force at the same state.
  std::vector<std::pair<int, Eigen::Vector3d>> node_forces(
      const Eigen::Vector3d& tool_centre, std::span<const Eigen::Vector3d> positions) const;

 private:
  bool holds(int surface, int triangle) const;
  // The removal rule, false when the spring goes; insertion applies it too.
  bool keeps(const InsertedSpring& s, const ContactFrame& frame,
             std::span<const Eigen::Vector3d> positions) const;
  // The slip rule: slides s's tool end so its tangential offset is within the cap.
  void slip(InsertedSpring& s, const ContactFrame& frame,
            std::span<const Eigen::Vector3d> positions) const;

  InsertSpringSettings settings_;
  std::vector<InsertedSpring> springs_;
};

}  // namespace hvss::deformation
