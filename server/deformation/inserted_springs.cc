#include "server/deformation/inserted_springs.h"

#include "server/collision/triangle_geometry.h"

#include <algorithm>
#include <stdexcept>

namespace hvss::deformation {
namespace {

struct Corners {
  Eigen::Vector3d a, b, c;
};

Corners corners(const std::array<int, 3>& nodes, std::span<const Eigen::Vector3d> positions) {
  return {positions[nodes[0]], positions[nodes[1]], positions[nodes[2]]};
}

// Outward unit normal of a surface triangle (the surface table's triangles are outward); zero for
// a degenerate triangle, which then never counts as "pulling away".
Eigen::Vector3d outward_normal(const Corners& t) {
  const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

std::array<int, 3> triangle_nodes(const ContactFrame& frame, int surface, int triangle) {
  const auto& t = (*frame.surfaces)[surface].triangles[triangle];
  return {static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])};
}

}  // namespace

Eigen::Vector3d InsertedSprings::material_point(const InsertedSpring& s,
                                                std::span<const Eigen::Vector3d> positions) {
  return s.barycentric[0] * positions[s.nodes[0]] + s.barycentric[1] * positions[s.nodes[1]] +
         s.barycentric[2] * positions[s.nodes[2]];
}

bool InsertedSprings::holds(int surface, int triangle) const {
  return std::any_of(springs_.begin(), springs_.end(), [&](const InsertedSpring& s) {
    return s.surface == surface && s.triangle == triangle;
  });
}

bool InsertedSprings::keeps(const InsertedSpring& s, const ContactFrame& frame,
                            std::span<const Eigen::Vector3d> positions) const {
  const bool material = settings_.anchor == SpringAnchor::material;
  const Eigen::Vector3d n = material ? outward_normal(corners(s.nodes, positions)) : s.rest_normal;
  const Eigen::Vector3d tissue = tissue_point(s, positions);
  const Eigen::Vector3d st = tool_point(s, frame.tool_centre) - tissue;
  const double outward = st.dot(n);
  const double tangential = (st - outward * n).norm();
  const double release = settings_.release_distance;
  if (outward > release || tangential > release) return false;  // pulled off / slipped
  // Released: it would pull, and the tool no longer covers its tissue end.
  return !(outward > 0 && (tissue - frame.tool_centre).norm() >= frame.tool_radius);
}

SpringUpdate InsertedSprings::update(const ContactFrame& frame,
                                     std::span<const Eigen::Vector3d> positions,
                                     std::span<const Eigen::Vector3d> rest) {
  const bool material = settings_.anchor == SpringAnchor::material;
  if (!material && rest.size() != positions.size()) {
    throw std::invalid_argument("InsertedSprings: the balance anchor needs the rest positions");
  }
  SpringUpdate out;
  // Removal first (header: released / pulled off / slipped), so a slipped spring whose triangle
  // is still touched is re-anchored below in the same step.
  const auto gone = std::remove_if(springs_.begin(), springs_.end(), [&](const InsertedSpring& s) {
    return !keeps(s, frame, positions);
  });
  out.removed = static_cast<int>(springs_.end() - gone);
  springs_.erase(gone, springs_.end());

  // Insertion: one spring per newly touched triangle, nearest contacts first, up to the cap.
  const double radius = frame.tool_radius;
  for (const auto& c : frame.contacts) {
    if (static_cast<int>(springs_.size()) >= settings_.max_springs) break;
    if (holds(c.surface, c.triangle)) continue;
    InsertedSpring s;
    s.surface = c.surface;
    s.triangle = c.triangle;
    s.nodes = triangle_nodes(frame, c.surface, c.triangle);
    s.barycentric = c.barycentric;
    s.tool_offset = -radius * c.normal;
    if (frame.first_contact) {
      // Touched already at the first-contact position: anchor where the tool first touched.
      const Corners t = corners(s.nodes, positions);
      const auto q =
          collision::geometry::closest_point_on_triangle(*frame.first_contact, t.a, t.b, t.c);
      const Eigen::Vector3d r = q.point - *frame.first_contact;
      const double dist = r.norm();
      if (dist > 0 && dist <= radius * (1 + settings_.first_contact_tolerance)) {
        s.barycentric = q.barycentric;
        s.tool_offset = radius / dist * r;
      }
    }
    if (!material) {
      s.balance = material_point(s, rest);
      s.rest_normal = outward_normal(corners(s.nodes, rest));
    }
    // Only a spring the removal rule would keep: a balance point the tool holds sideways by more
    // than the release distance (dragged by its neighbours, not pressed by the tool) gets none,
    // instead of a spring that would slip and come back every step.
    if (!keeps(s, frame, positions)) continue;
    springs_.push_back(s);
    ++out.inserted;
  }
  return out;
}

Eigen::Vector3d InsertedSprings::tool_force(const Eigen::Vector3d& tool_centre,
                                            std::span<const Eigen::Vector3d> positions) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& s : springs_) f -= settings_.stiffness * stretch(s, tool_centre, positions);
  return f;
}

std::vector<std::pair<int, Eigen::Vector3d>> InsertedSprings::node_forces(
    const Eigen::Vector3d& tool_centre, std::span<const Eigen::Vector3d> positions) const {
  std::vector<std::pair<int, Eigen::Vector3d>> out;
  out.reserve(3 * springs_.size());
  for (const auto& s : springs_) {
    const Eigen::Vector3d f = settings_.stiffness * stretch(s, tool_centre, positions);
    for (int k = 0; k < 3; ++k) out.emplace_back(s.nodes[k], s.barycentric[k] * f);
  }
  return out;
}

}  // namespace hvss::deformation
