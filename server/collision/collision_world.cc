#include "server/collision/collision_world.h"

#include "server/collision/fcl_mesh.h"
#include "server/collision/triangle_geometry.h"
#include "server/collision/triangle_surface.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace hvss::collision {

namespace {

// One surface in two representations over the same compacted vertices: FCL's BVH for the
// narrow phase, our own tree for what FCL cannot answer (see triangle_surface.h).
struct Surface {
  std::string name;
  std::vector<mesh::Index> nodes;  // local vertex -> index into the caller's positions array
  mesh::Index max_node = 0;
  TriangleSurface geometry;
  FclMesh fcl;
  std::vector<Eigen::Vector3d> scratch;  // gathered positions for update(), reused

  Surface(std::string n, std::vector<mesh::Index> nodes_in, mesh::Index max_node_in,
          TriangleSurface g, FclMesh f)
      : name(std::move(n)),
        nodes(std::move(nodes_in)),
        max_node(max_node_in),
        geometry(std::move(g)),
        fcl(std::move(f)) {}
};

}  // namespace

struct CollisionWorld::Impl {
  std::vector<Surface> surfaces;
  std::optional<std::vector<int>> tool_pairs;  // nullopt: every surface

  const Surface& at(int id) const {
    if (id < 0 || id >= static_cast<int>(surfaces.size())) {
      throw std::out_of_range("CollisionWorld: unknown surface id " + std::to_string(id));
    }
    return surfaces[static_cast<std::size_t>(id)];
  }

  template <typename Fn>
  void for_each_tool_surface(Fn&& fn) const {
    if (tool_pairs) {
      for (const int id : *tool_pairs) fn(id, surfaces[static_cast<std::size_t>(id)]);
    } else {
      for (std::size_t i = 0; i < surfaces.size(); ++i) fn(static_cast<int>(i), surfaces[i]);
    }
  }
};

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {}
CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

int CollisionWorld::add_surface(std::string name, std::span<const Eigen::Vector3d> positions,
                                std::span<const mesh::Triangle> triangles) {
  if (triangles.empty()) {
    throw std::invalid_argument("CollisionWorld::add_surface(" + name + "): no triangles");
  }
  // Compact: a surface usually uses a fraction of a body's nodes (the boundary of a tet mesh);
  // refits then touch only those.
  std::vector<mesh::Index> global_to_local(positions.size(), -1);
  std::vector<mesh::Index> nodes;
  std::vector<mesh::Triangle> local_triangles;
  local_triangles.reserve(triangles.size());
  mesh::Index max_node = 0;
  for (const auto& tri : triangles) {
    mesh::Triangle local{};
    for (int k = 0; k < 3; ++k) {
      const mesh::Index g = tri[static_cast<std::size_t>(k)];
      if (g < 0 || static_cast<std::size_t>(g) >= positions.size()) {
        throw std::out_of_range("CollisionWorld::add_surface(" + name + "): node index " +
                                std::to_string(g) + " outside positions");
      }
      auto& slot = global_to_local[static_cast<std::size_t>(g)];
      if (slot < 0) {
        slot = static_cast<mesh::Index>(nodes.size());
        nodes.push_back(g);
      }
      local[static_cast<std::size_t>(k)] = slot;
      max_node = std::max(max_node, g);
    }
    local_triangles.push_back(local);
  }
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(nodes.size());
  for (const mesh::Index g : nodes) vertices.push_back(positions[static_cast<std::size_t>(g)]);

  FclMesh fcl(vertices, local_triangles);
  TriangleSurface geometry(std::move(vertices), std::move(local_triangles));
  if (!geometry.closed()) {
    spdlog::warn("collision: surface '{}' is not closed; point_inside is only approximate", name);
  }
  if (geometry.orientation() < 0.0) {
    spdlog::debug("collision: surface '{}' winds inward; normals are flipped to point out", name);
  }
  spdlog::debug("collision: surface '{}' {} triangles, {} nodes, volume {:.3g} m^3", name,
                triangles.size(), nodes.size(), std::abs(geometry.enclosed_volume()));
  impl_->surfaces.emplace_back(std::move(name), std::move(nodes), max_node, std::move(geometry),
                               std::move(fcl));
  return static_cast<int>(impl_->surfaces.size()) - 1;
}

void CollisionWorld::update(int surface, std::span<const Eigen::Vector3d> positions) {
  impl_->at(surface);  // validates the id
  Surface& s = impl_->surfaces[static_cast<std::size_t>(surface)];
  if (static_cast<std::size_t>(s.max_node) >= positions.size()) {
    throw std::out_of_range("CollisionWorld::update(" + s.name + "): positions too short");
  }
  s.scratch.resize(s.nodes.size());
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    s.scratch[i] = positions[static_cast<std::size_t>(s.nodes[i])];
  }
  s.geometry.set_vertices(s.scratch);
  s.fcl.refit(s.scratch);
}

void CollisionWorld::set_tool_pairs(std::vector<int> surfaces) {
  for (const int id : surfaces) impl_->at(id);
  std::sort(surfaces.begin(), surfaces.end());
  surfaces.erase(std::unique(surfaces.begin(), surfaces.end()), surfaces.end());
  impl_->tool_pairs = std::move(surfaces);
}

int CollisionWorld::surface_count() const { return static_cast<int>(impl_->surfaces.size()); }

const std::string& CollisionWorld::surface_name(int surface) const {
  return impl_->at(surface).name;
}

std::vector<Contact> CollisionWorld::sphere_contacts(const Eigen::Vector3d& centre,
                                                     double radius) const {
  std::vector<Contact> contacts;
  impl_->for_each_tool_surface([&](int id, const Surface& s) {
    const TriangleSurface& g = s.geometry;
    // Broad phase: the sphere against the surface's bounding box.
    if (g.bounds().squaredExteriorDistance(centre) > radius * radius) return;
    const bool centre_inside = g.closed() && g.contains(centre);
    const std::size_t first_new = contacts.size();
    // Merge tolerance for the same surface point reached through neighbouring triangles.
    const double same_point = 1e-12 + 1e-9 * radius;

    const auto add = [&](int triangle, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& barycentric, double distance) {
      for (std::size_t i = first_new; i < contacts.size(); ++i) {
        if ((contacts[i].point - point).norm() <= same_point) return;
      }
      Eigen::Vector3d normal;
      if (distance > same_point) {
        normal = (centre - point) / distance;  // tissue -> tool when the centre is outside
        if (centre_inside) normal = -normal;   // still outward: from the centre to the surface
      } else {
        normal = g.outward_normal(triangle);  // centre on the surface: the face decides
      }
      const double depth = centre_inside ? radius + distance : radius - distance;
      contacts.push_back({id, triangle, barycentric, point, normal, depth});
    };

    // Narrow phase: FCL says which triangles touch; depth and normal are ours (FCL's depth is
    // negative and its num_max_contacts = 1 answer is not the deepest, docs/ARCHITECTURE.md).
    for (const int t : s.fcl.sphere_triangles(centre, radius)) {
      const auto& tri = g.triangles()[static_cast<std::size_t>(t)];
      const auto& v = g.vertices();
      const geometry::ClosestPoint cp =
          geometry::closest_point_on_triangle(centre, v[tri[0]], v[tri[1]], v[tri[2]]);
      const double distance = (cp.point - centre).norm();
      // Strictly closer than the radius counts, as in sphere_penetrates (a touching sphere has
      // depth 0 and no force). FCL's own tolerance may report slightly farther triangles.
      if (centre_inside ? distance > radius : distance >= radius) continue;
      add(t, cp.point, cp.barycentric, distance);
    }
    if (centre_inside && contacts.size() == first_new) {
      // Whole sphere inside the closed surface: FCL reports nothing, the nearest way out counts.
      const SurfacePoint sp = g.closest(centre);
      add(sp.triangle, sp.point, sp.barycentric, sp.distance);
    }
  });
  // Most significant first. Outside: nearest surface point = deepest. Centre inside a surface
  // (the worse case, listed first): nearest surface point = the way out, whose depth r + distance
  // is the true penetration; farther triangles have a larger r + distance but are not deeper.
  std::stable_sort(contacts.begin(), contacts.end(), [&](const Contact& a, const Contact& b) {
    const bool a_in = a.depth > radius;
    const bool b_in = b.depth > radius;
    if (a_in != b_in) return a_in;
    return a_in ? a.depth < b.depth : a.depth > b.depth;
  });
  return contacts;
}

bool CollisionWorld::sphere_penetrates(const Eigen::Vector3d& centre, double radius) const {
  bool hit = false;
  impl_->for_each_tool_surface([&](int, const Surface& s) {
    if (hit) return;
    const TriangleSurface& g = s.geometry;
    if (g.bounds().squaredExteriorDistance(centre) >= radius * radius) return;
    hit = g.any_within(centre, radius) || (g.closed() && g.contains(centre));
  });
  return hit;
}

bool CollisionWorld::point_inside(int surface, const Eigen::Vector3d& p) const {
  return impl_->at(surface).geometry.contains(p);
}

std::optional<double> CollisionWorld::sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                            double radius) const {
  if (sphere_penetrates(from, radius)) return 0.0;
  std::optional<double> first;
  impl_->for_each_tool_surface([&](int, const Surface& s) {
    if (const auto t = s.geometry.sweep(from, to, radius); t && (!first || *t < *first)) first = t;
  });
  return first;
}

}  // namespace hvss::collision
