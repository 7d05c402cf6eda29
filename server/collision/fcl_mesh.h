#pragma once
// The only door to FCL. `#include <fcl/fcl.h>` costs ~10 s and 400 MB per translation unit
// (DESIGN.md "FCL 0.7 (measured)"), so exactly one .cc (fcl_mesh.cc) includes it and this header
// hides it behind a pimpl. Internal to hvss_collision (tests may use it to show what FCL alone
// reports); other stages use CollisionWorld.

#include "common/mesh/tet_mesh.h"

#include <Eigen/Core>

#include <memory>
#include <span>
#include <vector>

namespace hvss::collision {

// An FCL BVHModel<AABB> over one triangle surface, with identity pose (vertices are world
// coordinates; deformation moves vertices, not a transform).
class FclMesh {
 public:
  FclMesh(std::span<const Eigen::Vector3d> vertices, std::span<const mesh::Triangle> triangles);
  ~FclMesh();
  FclMesh(FclMesh&&) noexcept;
  FclMesh& operator=(FclMesh&&) noexcept;
  FclMesh(const FclMesh&) = delete;
  FclMesh& operator=(const FclMesh&) = delete;

  // Refit bottom-up, same tree topology (what endUpdateModel(refit = true, bottomup = true) does,
  // without its previous-vertex bookkeeping; see fcl_mesh.cc).
  void refit(std::span<const Eigen::Vector3d> vertices);

  // FCL sphere-mesh narrow phase with every contact requested (num_max_contacts = triangle
  // count: with 1 FCL stops at the first triangle found, not the deepest). Returns the ids of the
  // triangles FCL reports, sorted and unique (FCL may repeat them). FCL's depth/normal are
  // not even computed: the caller recomputes them exactly per triangle.
  std::vector<int> sphere_triangles(const Eigen::Vector3d& centre, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::collision
