#include "server/deformation/contact_surface.h"

#include "server/collision/triangle_geometry.h"
#include "server/deformation/sphere_penetration.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hvss::deformation {

namespace {

// Every surface the tool can touch (the scene's tool.touches; default all). Not only those the
// frame's contacts name: after the tool has moved away (no contact at the preprocessing) the
// compressed tissue can still spring back into it during the sub-steps.
std::vector<int> all_surfaces(const ContactFrame& frame) {
  return frame.surfaces == nullptr ? std::vector<int>{} : scene::tool_surfaces(*frame.surfaces);
}

// Global node ranges [first, last) of the bodies of those surfaces, interior nodes included (a
// deep press can bring them in).
std::vector<std::pair<int, int>> tool_bodies(const ContactFrame& frame,
                                             const tissue::MassPointModel& model) {
  std::vector<int> bodies;
  if (frame.surfaces == nullptr) return {};
  for (const auto& s : *frame.surfaces) {
    if (s.tool_contact) bodies.push_back(s.body);
  }
  std::sort(bodies.begin(), bodies.end());
  bodies.erase(std::unique(bodies.begin(), bodies.end()), bodies.end());
  std::vector<std::pair<int, int>> out;
  for (int b : bodies)
    out.emplace_back(model.node_offset(b), model.node_offset(b) + model.node_count(b));
  return out;
}

// Inelastic placement (resolve_onto_tool, step 3): keep the velocity but the part towards the tool.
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

HoldLaw hold_law(double gap, double stiffness, double band) {
  if (band <= 0) return {stiffness * std::max(0.0, -gap), gap < 0 ? stiffness : 0.0};
  if (gap >= band) return {0, 0};
  if (gap >= 0) {
    const double w = band - gap;
    return {stiffness * w * w / (2 * band), stiffness * w / band};
  }
  return {stiffness * (0.5 * band - gap), stiffness};
}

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
  const double trigger = r - std::max(options.trigger_depth, 2 * options.margin);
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

void ContactSurfaceDeformation::apply(const ContactFrame& frame, tissue::MassPointModel& model,
                                      ContactLoads& loads) {
  if (options_.hold_stiffness > 0) {
    // The hold resolves shallow penetrations inside the implicit solve; only points deeper than
    // place_depth (a tool jump) are placed first, so the spring never starts far from its anchor.
    ContactSurfaceOptions pre = options_;
    pre.trigger_depth = std::max(options_.place_depth, 2 * options_.margin);
    resolve_onto_tool(frame, model, pre);
  } else {
    last_ = resolve_onto_tool(frame, model, options_);
  }
  hold(frame, model, loads);
}

void ContactSurfaceDeformation::hold(const ContactFrame& frame, tissue::MassPointModel& model,
                                     ContactLoads& loads) {
  const int count = model.node_count();
  if (static_cast<int>(slot_.size()) != count) {  // first step (or a new model)
    held_.clear();
    slot_.assign(count, -1);
  }
  // Let go of the previous step's holds; the ones that stay are added again below (the server
  // step removes a load no tool renews). Unilateral (active set): a node whose hold pulled it
  // towards the tool at the end of the last sub-steps (its load f - K (x - x0) along n negative:
  // the tissue was leaving) is released.
  std::vector<int>& released = released_;
  released.clear();
  for (const Hold& h : held_) {
    slot_[h.node] = -1;
    if (h.pulled) released.push_back(h.node);
  }
  for (int node : released) slot_[node] = -2;  // not held again this step
  held_.clear();

  const double k = options_.hold_stiffness;
  if (k > 0 && frame.surfaces != nullptr) {
    const auto x = model.positions();
    const Eigen::Vector3d& c = frame.tool_centre;
    const double r = frame.tool_radius;
    const double target = r - options_.margin;
    const double inside = r - 0.5 * options_.margin;  // held: on or inside the contact surface
    const auto bodies = tool_bodies(frame, model);
    const auto surfaces = all_surfaces(frame);
    const double band = options_.hold_band;
    // Backward Euler evaluates the hold at the end of the step, so each face's law is linearised
    // at the gap it is heading for: its gap now minus how far it approaches the tool in one step
    // at its present speed. A tissue that follows a withdrawing tool (or a tool that slides onto
    // it) is caught within the band instead of one step late.
    const auto velocities = model.velocities();
    const double reach = 3 * band;  // faces up to two bands beyond the band may arrive in a step
    const auto faces = overlapping_faces(*frame.surfaces, surfaces, x, c, inside + reach);
    const auto heading = [&](const Eigen::Vector3d& velocity, const Eigen::Vector3d& n,
                             double gap) {
      const double approach = std::max(0.0, -velocity.dot(n)) * frame.step_s;
      return gap - approach;
    };
    const auto add = [&](int node, const Eigen::Vector3d& f, const Eigen::Matrix3d& stiffness) {
      if (slot_[node] == -2) return;
      if (slot_[node] < 0) {
        slot_[node] = static_cast<int>(held_.size());
        held_.push_back({node, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero(), x[node], false});
      }
      held_[slot_[node]].force += f;
      held_[slot_[node]].stiffness += stiffness;
    };
    // Every face that cuts into the contact surface, at its closest point (header): this covers
    // the surface nodes inside the tool (a face whose closest point is that node) and the coarse
    // case of faces cut while their vertices are outside.
    for (const auto& face : faces) {
      if (face.distance < 1e-12) continue;
      const Eigen::Vector3d n = (face.point - c) / face.distance;
      const double gap = face.distance - target;
      Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
      for (int j = 0; j < 3; ++j) velocity += face.barycentric[j] * velocities[face.nodes[j]];
      const double predicted = heading(velocity, n, gap);
      const HoldLaw law = hold_law(predicted, k, band);
      if (law.stiffness == 0) continue;
      // The law's tangent at the predicted gap, as a load at the present position.
      const double force_now = law.force - law.stiffness * (gap - predicted);
      for (int j = 0; j < 3; ++j) {
        const double b = face.barycentric[j];
        if (b <= 0 || model.is_fixed(face.nodes[j])) continue;
        add(face.nodes[j], b * force_now * n, b * law.stiffness * n * n.transpose());
      }
    }
    // Nodes inside the tool that no such face holds (interior nodes of a deep press).
    for (const auto& [first, last] : bodies) {
      if (faces.empty()) break;  // nothing reaches into the sphere
      for (int i = first; i < last; ++i) {
        if (model.is_fixed(i) || slot_[i] != -1) continue;
        const Eigen::Vector3d v = x[i] - c;
        const double d = v.norm();
        if (d >= inside || d < 1e-12) continue;
        const Eigen::Vector3d n = v / d;
        const HoldLaw law = hold_law(d - target, k, band);
        add(i, law.force * n, law.stiffness * n * n.transpose());
      }
    }
  }
  for (int node : released) slot_[node] = slot_[node] == -2 ? -1 : slot_[node];
  for (const Hold& h : held_) loads.add(h.node, h.force, h.stiffness);
}

void ContactSurfaceDeformation::after_tissue_step(const ContactFrame& frame,
                                                  tissue::MassPointModel& model) {
  // The hold's reaction on the tool at the state the sub-steps reached (the load each node felt,
  // f - K (x - x0), as the integrator evaluates it).
  hold_force_.setZero();
  const auto x = model.positions();
  for (Hold& h : held_) {
    const Eigen::Vector3d load = h.force - h.stiffness * (x[h.node] - h.reference);
    hold_force_ -= load;
    // K (x - c) points out of the tool (K = k n n^T, n from the centre): a load against it pulls.
    const Eigen::Vector3d out = h.stiffness * (x[h.node] - frame.tool_centre);
    h.pulled = out.norm() > 0 && load.dot(out.normalized()) < -options_.release_force;
  }
  ContactSurfaceOptions post = options_;
  // With the hold, a held point sinks by its load / hold_stiffness: re-placing it at every step
  // would jolt the tissue, so only what sinks beyond half the tolerance is placed.
  if (options_.hold_stiffness > 0) post.trigger_depth = 0.5 * options_.tolerance;
  last_ = resolve_onto_tool(frame, model, post);
}

}  // namespace hvss::deformation
