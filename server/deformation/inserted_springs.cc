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

Eigen::Vector3d InsertedSprings::frictionless_tool_point(const Eigen::Vector3d& tissue,
                                                         const Eigen::Vector3d& tool_centre,
                                                         double tool_radius,
                                                         const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d v = tissue - tool_centre;
  const double len = v.norm();
  return tool_centre + tool_radius * (len > 1e-12 ? Eigen::Vector3d(v / len) : fallback);
}

bool InsertedSprings::keeps(const InsertedSpring& s, const ContactFrame& frame,
                            std::span<const Eigen::Vector3d> positions) const {
  const bool material = settings_.anchor == SpringAnchor::material;
  const Eigen::Vector3d n = material ? outward_normal(corners(s.nodes, positions)) : s.rest_normal;
  const Eigen::Vector3d tissue = tissue_point(s, positions);
  const double outward = (tool_point(s, frame.tool_centre) - tissue).dot(n);
  if (outward > settings_.release_distance) return false;  // pulled off
  // Released: it would pull, and the tool no longer covers its tissue end.
  return !(outward > 0 && (tissue - frame.tool_centre).norm() >= frame.tool_radius);
}

void InsertedSprings::slip(InsertedSpring& s, const ContactFrame& frame,
                           std::span<const Eigen::Vector3d> positions) const {
  const Eigen::Vector3d& c = frame.tool_centre;
  const double r = frame.tool_radius;
  const Eigen::Vector3d tissue = tissue_point(s, positions);
  const Eigen::Vector3d tool = tool_point(s, c);
  // Fallback for a tissue end at the very centre: keep the current direction.
  const Eigen::Vector3d here = s.tool_offset.norm() > 0
                                   ? Eigen::Vector3d(s.tool_offset.normalized())
                                   : Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d nearest = frictionless_tool_point(tissue, c, r, here);
  const Eigen::Vector3d t = tool - nearest;
  const double depth = std::max(0.0, r - (tissue - c).norm());
  const double cap = std::min(settings_.release_distance, settings_.friction * depth);
  const double len = t.norm();
  if (len <= cap) return;
  const Eigen::Vector3d slid = nearest + (cap / len) * t - c;
  s.tool_offset = slid.norm() > 1e-12 ? Eigen::Vector3d(r * slid.normalized()) : nearest - c;
}

SpringUpdate InsertedSprings::update(const ContactFrame& frame,
                                     std::span<const Eigen::Vector3d> positions,
                                     std::span<const Eigen::Vector3d> rest) {
  const bool material = settings_.anchor == SpringAnchor::material;
  if (!material && rest.size() != positions.size()) {
    throw std::invalid_argument("InsertedSprings: the balance anchor needs the rest positions");
  }
  SpringUpdate out;
  // Removal first (header: released / pulled off), then the slip of the springs that stay.
  const auto gone = std::remove_if(springs_.begin(), springs_.end(), [&](const InsertedSpring& s) {
    return !keeps(s, frame, positions);
  });
  out.removed = static_cast<int>(springs_.end() - gone);
  springs_.erase(gone, springs_.end());
  for (auto& s : springs_) {
    const Eigen::Vector3d before = s.tool_offset;
    slip(s, frame, positions);
    if (s.tool_offset != before) ++out.slipped;
  }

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
    bool at_first_contact = false;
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
        at_first_contact = true;
      }
    }
    if (!material) {
      s.balance = material_point(s, rest);
      s.rest_normal = outward_normal(corners(s.nodes, rest));
    }
    if (!at_first_contact) {
      // Tool end facing the tissue end (header: e*); for the material anchor this is
      // c - radius n, n the contact normal.
      s.tool_offset = frictionless_tool_point(tissue_point(s, positions), frame.tool_centre, radius,
                                              -c.normal) -
                      frame.tool_centre;
    }
    // Only a spring the removal rule would keep (a balance point outside the tool gets none).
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

Eigen::Matrix3d InsertedSprings::tool_stiffness(const Eigen::Vector3d& tool_centre,
                                                double tool_radius,
                                                std::span<const Eigen::Vector3d> positions) const {
  const double k = settings_.stiffness;
  Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
  for (const InsertedSpring& s : springs_) {
    const Eigen::Vector3d tissue = tissue_point(s, positions);
    const Eigen::Vector3d fallback =
        s.rest_normal.norm() > 0 ? Eigen::Vector3d(-s.rest_normal) : Eigen::Vector3d(0, 0, -1);
    const Eigen::Vector3d t = tool_point(s, tool_centre) -
                              frictionless_tool_point(tissue, tool_centre, tool_radius, fallback);
    const double depth = std::max(0.0, tool_radius - (tissue - tool_centre).norm());
    const double cap = std::min(settings_.release_distance, settings_.friction * depth);
    out += k * Eigen::Matrix3d::Identity();
    if (t.norm() > 1e-12 && t.norm() >= cap * (1 - 1e-6))
      out -= k * t * t.transpose() / t.squaredNorm();
  }
  return out;
}

}  // namespace hvss::deformation
