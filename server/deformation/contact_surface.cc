#include "server/deformation/contact_surface.h"

#include "server/collision/triangle_geometry.h"
#include "server/deformation/sphere_penetration.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hvss::deformation {

namespace {

// Every surface of the table. Not only those the frame's contacts name: after the tool has moved
// away (no contact at the preprocessing) the compressed tissue can still spring back into it during
// the sub-steps. The scene restricts no tool pairs (CollisionWorld::set_tool_pairs is unused), so
// every surface can touch the tool.
std::vector<int> all_surfaces(const ContactFrame& frame) {
  std::vector<int> out;
  if (frame.surfaces == nullptr) return out;
  for (int s = 0; s < static_cast<int>(frame.surfaces->size()); ++s) out.push_back(s);
  return out;
}

// Global node ranges [first, last) of the bodies of those surfaces, interior nodes included (a
// deep press can bring them in).
std::vector<std::pair<int, int>> tool_bodies(const ContactFrame& frame,
                                             const tissue::MassPointModel& model) {
  std::vector<int> bodies;
  if (frame.surfaces == nullptr) return {};
  for (const auto& s : *frame.surfaces) bodies.push_back(s.body);
  std::sort(bodies.begin(), bodies.end());
  bodies.erase(std::unique(bodies.begin(), bodies.end()), bodies.end());
  std::vector<std::pair<int, int>> out;
  for (int b : bodies)
    out.emplace_back(model.node_offset(b), model.node_offset(b) + model.node_count(b));
  return out;
}

// Inelastic placement (header, step 3): keep the velocity but the part towards the tool.
void place(tissue::MassPointModel& model, int node, const Eigen::Vector3d& position,
           const Eigen::Vector3d& out_of_tool) {
  Eigen::Vector3d v = model.velocities()[node];
  const double towards = v.dot(out_of_tool);
  if (towards < 0) v -= towards * out_of_tool;
  model.move_node(node, position, v);
}

Eigen::Vector3d face_fallback_direction(std::span<const Eigen::Vector3d> x,
                                        const std::array<int, 3>& nodes,
                                        const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d normal = (x[nodes[1]] - x[nodes[0]]).cross(x[nodes[2]] - x[nodes[0]]);
  return normal.norm() > 0 ? Eigen::Vector3d(-normal.normalized()) : fallback;
}

}  // namespace

ToolPenetration tool_penetration(const ContactFrame& frame, const tissue::MassPointModel& model) {
  ToolPenetration out;
  if (frame.surfaces == nullptr) return out;
  const auto x = model.positions();
  const Eigen::Vector3d& c = frame.tool_centre;
  const double r = frame.tool_radius;
  out.node_depth = out.face_depth = -r;  // nothing within the sphere's reach
  for (const auto& [first, last] : tool_bodies(frame, model)) {
    for (int i = first; i < last; ++i) {
      out.node_depth = std::max(out.node_depth, r - (x[i] - c).norm());
    }
  }
  for (const auto& f : overlapping_faces(*frame.surfaces, all_surfaces(frame), x, c, r)) {
    out.face_depth = std::max(out.face_depth, r - f.distance);
  }
  return out;
}

ContactResolution resolve_onto_tool(const ContactFrame& frame, tissue::MassPointModel& model,
                                    const ContactSurfaceOptions& options) {
  ContactResolution out;
  if (frame.surfaces == nullptr) return out;
  const Eigen::Vector3d& c = frame.tool_centre;
  const double r = frame.tool_radius;
  // The contact surface, a hair inside the tool so the points stay in contact (header), and the
  // depth below which a point counts as penetrating (so held points are not re-placed).
  const double target = r - options.margin;
  const double trigger = r - 2 * options.margin;
  // Away from the tool, for a point exactly at the centre (contact normals point to the tool).
  const Eigen::Vector3d fallback = frame.in_contact()
                                       ? Eigen::Vector3d(-frame.contacts.front().normal)
                                       : Eigen::Vector3d(0, 0, -1);
  const auto bodies = tool_bodies(frame, model);
  const auto surfaces = all_surfaces(frame);
  const auto x = model.positions();  // live view: move_node updates it

  for (out.passes = 1; out.passes <= options.max_passes; ++out.passes) {
    int moves = 0;
    // Step 1: nodes inside the sphere onto it, radially (the sphere's closest point).
    for (const auto& [first, last] : bodies) {
      for (int i = first; i < last; ++i) {
        const Eigen::Vector3d v = x[i] - c;
        const double d = v.norm();
        if (d >= trigger || model.is_fixed(i)) continue;
        const Eigen::Vector3d n = d > 1e-12 ? Eigen::Vector3d(v / d) : fallback;
        place(model, i, c + target * n, n);
        ++moves;
        ++out.node_moves;
      }
    }
    // Step 2: faces that still cut into the sphere, least-norm over their free vertices.
    for (const auto& face : overlapping_faces(*frame.surfaces, surfaces, x, c, trigger)) {
      // Earlier corrections in this pass may have moved shared vertices: measure again.
      const auto cp = collision::geometry::closest_point_on_triangle(
          c, x[face.nodes[0]], x[face.nodes[1]], x[face.nodes[2]]);
      const double distance = (cp.point - c).norm();
      if (distance >= trigger) continue;
      const Eigen::Vector3d n = distance > 1e-12 ? Eigen::Vector3d((cp.point - c) / distance)
                                                 : face_fallback_direction(x, face.nodes, fallback);
      const double depth = target - distance;
      Eigen::Vector3d w = cp.barycentric;
      for (int k = 0; k < 3; ++k) {
        if (model.is_fixed(face.nodes[k])) w[k] = 0;
      }
      const double w2 = w.squaredNorm();
      if (w2 < 1e-12) {
        ++out.blocked_faces;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        if (w[k] == 0) continue;
        const int node = face.nodes[k];
        place(model, node, x[node] + (w[k] * depth / w2) * n, n);
      }
      ++moves;
      ++out.face_moves;
    }
    if (moves == 0) break;
  }
  out.passes = std::min(out.passes, options.max_passes);
  const ToolPenetration left = tool_penetration(frame, model);
  out.max_node_depth = std::max(0.0, left.node_depth);
  out.max_face_depth = std::max(0.0, left.face_depth);
  return out;
}

void ContactSurfaceDeformation::apply(const ContactFrame& frame, tissue::MassPointModel& model) {
  model.clear_external_forces();
  last_ = resolve_onto_tool(frame, model, options_);
}

void ContactSurfaceDeformation::after_tissue_step(const ContactFrame& frame,
                                                  tissue::MassPointModel& model) {
  last_ = resolve_onto_tool(frame, model, options_);
}

}  // namespace hvss::deformation
