#pragma once
// Collision detection for the preprocessing step (paper, section II.A): the tissue surfaces, a
// sphere tool, and the queries Algorithm I (backtracking.h) and the deformation / response steps
// need. FCL does the narrow phase behind a pimpl (this header is FCL-free on purpose: including
// FCL costs ~10 s and 400 MB per translation unit). Everything FCL gets wrong or cannot do for a
// sphere tool (docs/ARCHITECTURE.md) is computed here exactly: per-triangle closest
// points, depth, outward normals, point-in-mesh, and the swept first time of contact.
//
// Threading: const queries share no mutable state and may run concurrently; add_surface, update
// and set_tool_pairs must not overlap with anything else.

#include "common/mesh/tet_mesh.h"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hvss::collision {

struct Contact {
  int surface;                  // id returned by add_surface
  int triangle;                 // index into that surface's triangles
  Eigen::Vector3d barycentric;  // of the contact point on that triangle (sums to 1)
  Eigen::Vector3d point;        // closest point on the tissue surface
  Eigen::Vector3d normal;       // unit, from tissue towards the tool (outward)
  double depth;                 // penetration depth >= 0 (m)
};

class CollisionWorld {
 public:
  CollisionWorld();
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // A deforming closed surface: triangles index into `positions` (a body's or the model's global
  // node array). Only the nodes the triangles use are copied. Returns the surface id (0, 1, ...).
  // Throws std::invalid_argument / std::out_of_range on an empty surface or a bad index. An open
  // surface is accepted with a warning: contacts work, inside/outside is then only approximate.
  int add_surface(std::string name, std::span<const Eigen::Vector3d> positions,
                  std::span<const mesh::Triangle> triangles);
  // Refit (not rebuild) the BVHs after the nodes moved; same positions layout as add_surface.
  void update(int surface, std::span<const Eigen::Vector3d> positions);
  // Which surfaces a tool can touch at all (the scene says which pairs matter); default all
  // (including surfaces added later). Throws std::out_of_range on an unknown id.
  void set_tool_pairs(std::vector<int> surfaces);

  int surface_count() const;
  const std::string& surface_name(int surface) const;

  // Broad phase over surfaces (AABBs) then FCL's narrow phase: all contacts of a sphere tool.
  // One contact per touching triangle, depth/normal recomputed exactly from the closest point
  // (Ericson), nearest surface point first (deepest first when the centre is outside; centre-
  // inside contacts, depth > radius, come before all others). Contacts at the same surface point (a
  // shared vertex/edge) are merged into one (lowest triangle id). When the centre is inside a
  // closed surface, depth = radius + distance and the normal is flipped so it still points outward;
  // if the centre is so deep that no triangle is within the radius (FCL then reports nothing), the
  // closest surface point is returned as the single contact of that surface.
  std::vector<Contact> sphere_contacts(const Eigen::Vector3d& centre, double radius) const;
  // Algorithm I's IsInside for a sphere tool: true when the sphere overlaps a surface (some
  // triangle strictly closer than radius) OR its centre is inside a closed surface (FCL reports no
  // collision for a shape entirely inside a closed mesh, so point_inside is our own).
  bool sphere_penetrates(const Eigen::Vector3d& centre, double radius) const;
  // Point-in-mesh: ray parity through the surface's own AABB tree, several directions, winding
  // number fallback (see triangle_surface.h).
  bool point_inside(int surface, const Eigen::Vector3d& p) const;
  // Continuous check of a sphere moving from -> to (straight line): the first time in [0, 1] at
  // which it touches a surface, exact (swept sphere vs triangles), or nullopt. Returns 0 when it
  // already penetrates at `from`. Catches thin parts a discrete check at the end points misses.
  std::optional<double> sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::collision
