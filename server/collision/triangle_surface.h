#pragma once
// One closed triangle surface with the project's own AABB tree (FCL-free). It answers what FCL
// cannot or answers badly (FCL 0.7's limits: docs/ARCHITECTURE.md):
//   - point-in-mesh (Algorithm I's IsInside needs it: FCL sees only surfaces, a shape entirely
//     inside a closed mesh reports no collision),
//   - exact closest points (depth/normal per triangle),
//   - the exact first time of contact of a moving sphere (sweep).
// The tree is built once from the rest shape and refitted (not rebuilt) when nodes move, like
// FCL's BVH: the topology never changes, only the boxes grow or shrink.

#include "common/mesh/tet_mesh.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace hvss::collision {

struct SurfacePoint {
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  double distance = 0.0;
};

class TriangleSurface {
 public:
  // `vertices` are local (compacted) vertices; triangles index into them.
  TriangleSurface(std::vector<Eigen::Vector3d> vertices, std::vector<mesh::Triangle> triangles);

  // Move the vertices (same count) and refit the tree bottom-up.
  void set_vertices(std::span<const Eigen::Vector3d> vertices);

  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  const std::vector<mesh::Triangle>& triangles() const { return triangles_; }
  const Eigen::AlignedBox3d& bounds() const { return nodes_.front().box; }
  // True when every edge is shared by exactly two triangles (inside/outside is then well defined).
  bool closed() const { return closed_; }
  // +1 when the triangles wind outward (positive enclosed volume), -1 when inward.
  double orientation() const { return orientation_; }
  double enclosed_volume() const { return orientation_ * volume_abs_; }
  // Unit normal of triangle t pointing out of the enclosed volume (zero for a degenerate one).
  Eigen::Vector3d outward_normal(int t) const;

  // Point-in-mesh. Ray parity through the tree along a fixed oblique direction; a ray that grazes
  // an edge/vertex, runs in a face plane or starts on the surface is thrown away and another
  // direction tried; after three failures the generalized winding number decides (>= 1/2).
  bool contains(const Eigen::Vector3d& p) const;
  // Generalized winding number (Jacobson, Kavan, Sorkine-Hornung 2013), O(triangles): 1 inside,
  // 0 outside (jumps on the surface itself); sign-corrected by orientation().
  double winding_number(const Eigen::Vector3d& p) const;

  // Closest surface point to p (exact, best-first tree descent).
  SurfacePoint closest(const Eigen::Vector3d& p) const;
  // Whether some triangle is strictly closer than r to p (early exit).
  bool any_within(const Eigen::Vector3d& p, double r) const;
  // Calls fn(triangle) for every triangle whose box is within r of p (candidates only).
  void for_each_candidate(const Eigen::Vector3d& p, double r,
                          const std::function<void(int)>& fn) const;
  // First time in [0,1] at which a sphere of radius r moving from -> to touches the surface.
  std::optional<double> sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double r) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1;  // internal: children at left, right; leaf: left == -1
    int right = -1;
    int first = 0;  // leaf: order_[first, first + count)
    int count = 0;
  };

  int build(int first, int count, std::vector<Eigen::Vector3d>& centroids);
  void refit();
  void update_orientation();
  Eigen::AlignedBox3d triangle_box(int t) const;
  // Parity along one direction; nullopt when some hit was degenerate.
  std::optional<bool> ray_parity(const Eigen::Vector3d& p, const Eigen::Vector3d& dir) const;

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<mesh::Triangle> triangles_;
  std::vector<int> order_;   // triangle ids, leaves own contiguous ranges
  std::vector<Node> nodes_;  // nodes_[0] is the root; children always after their parent
  bool closed_ = false;
  double orientation_ = 1.0;
  double volume_abs_ = 0.0;
};

}  // namespace hvss::collision
