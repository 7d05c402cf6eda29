#pragma once
// The only door to FCL. `#include <fcl/fcl.h>` costs ~10 s and 400 MB per translation unit
// (docs/ARCHITECTURE.md), so exactly one .cc (fcl_mesh.cc) includes it and this header
// hides it behind a pimpl. Internal to hvss_collision (tests may use it to show what FCL alone
// reports); other stages use CollisionWorld.

#include "common/mesh/tet_mesh.h"

#include <Eigen/Core>

#include <memory>
#include <optional>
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

  // FCL's continuous collision (fcl::continuousCollide, translation motion) of a sphere moving
  // from `from` to `to` against this mesh held still: the time of contact in [0, 1] FCL reports,
  // or nullopt if FCL sees none. Solver CCDC_NAIVE (64 samples, then FCL's refinement): FCL 0.7's
  // conservative advancement, the solver meant for this, reports no contact at all for a sphere
  // against a BVHModel<AABB> crossing a 2 mm membrane (collision_test.cc). Naive finds the
  // exact time but costs ~1.9 ms per call on a 1200-triangle membrane (one loaded run), ~500x the
  // exact swept sphere of TriangleSurface::sweep and half the 4 ms server step, so the server
  // detects tunnelling with the exact sweep; this is its cross-check against FCL in the tests.
  std::optional<double> sphere_time_of_contact(const Eigen::Vector3d& from,
                                               const Eigen::Vector3d& to, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hvss::collision
