#include "common/mesh/boundary_surface.h"

#include "common/mesh/mesh_validation.h"
#include "tests/unit/mesh/test_meshes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace hvss::mesh {
namespace {

using ::testing::HasSubstr;
using testing::kuhn_grid;
using testing::total_volume;

// Divergence theorem: the volume enclosed by a closed, outward-oriented surface is
// sum over triangles of det(a, b, c) / 6, i.e. the signed volume of (origin, a, b, c).
double enclosed_volume(const TetMesh& mesh, const BoundarySurface& s) {
  double v = 0;
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const Triangle& t : s.triangles) {
    v += signed_volume(origin, mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]]);
  }
  return v;
}

TEST(MeshBoundary, CubeOfSixTetsIsClosedManifoldAndOutward) {
  TetMesh cube = kuhn_grid(1, 2.0);
  const BoundarySurface s = extract_boundary(cube);
  EXPECT_EQ(s.triangles.size(), 12u);  // 6 square faces, 2 triangles each
  EXPECT_TRUE(s.closed) << s.problem;
  EXPECT_TRUE(s.manifold) << s.problem;
  EXPECT_EQ(s.components, 1);
  EXPECT_TRUE(s.problem.empty());
  // Outward normals: enclosed volume positive and equal to the cube's 8.
  EXPECT_NEAR(enclosed_volume(cube, s), 8.0, 1e-12);
  EXPECT_EQ(surface_nodes(s).size(), 8u);
}

TEST(MeshBoundary, OutwardRegardlessOfTetOrientation) {
  // kuhn_grid mixes orientations; validation reorients. Both must give the same outward surface.
  TetMesh raw = kuhn_grid(3, 0.5);
  TetMesh fixed = raw;
  const LoadReport report = validate_and_repair(fixed, "grid");
  EXPECT_GT(report.reoriented_tets, 0);
  const double volume = total_volume(fixed);
  EXPECT_NEAR(volume, 1.5 * 1.5 * 1.5, 1e-12);
  for (const TetMesh* m : {&raw, &fixed}) {
    const BoundarySurface s = extract_boundary(*m);
    EXPECT_TRUE(s.closed && s.manifold) << s.problem;
    EXPECT_EQ(s.triangles.size(), 6u * 9u * 2u);
    EXPECT_NEAR(enclosed_volume(*m, s), volume, 1e-12);
  }
}

TEST(MeshBoundary, SurfaceNodesAreSortedUniqueBoundaryPoints) {
  const TetMesh grid = kuhn_grid(2);
  const auto nodes = surface_nodes(extract_boundary(grid));
  EXPECT_EQ(nodes.size(), 26u);  // 27 grid points minus the centre
  EXPECT_TRUE(std::is_sorted(nodes.begin(), nodes.end()));
  EXPECT_EQ(std::find(nodes.begin(), nodes.end(), 13), nodes.end());  // centre (1,1,1)
}

TEST(MeshBoundary, TetsTouchingAtOneVertexAreNotManifold) {
  TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  m.tets = {{0, 1, 2, 3}, {0, 4, 5, 6}};
  const BoundarySurface s = extract_boundary(m);
  EXPECT_EQ(s.triangles.size(), 8u);
  EXPECT_TRUE(s.closed);  // every edge still has two triangles
  EXPECT_FALSE(s.manifold);
  EXPECT_EQ(s.components, 2);
  EXPECT_THAT(s.problem, HasSubstr("1 vertices join separate surface sheets"));
}

TEST(MeshBoundary, TetsTouchingAlongAnEdgeAreNeitherClosedNorManifold) {
  TetMesh m;
  m.points = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  m.tets = {{0, 1, 2, 3}, {0, 1, 4, 5}};
  const BoundarySurface s = extract_boundary(m);
  EXPECT_FALSE(s.closed);
  EXPECT_FALSE(s.manifold);
  EXPECT_THAT(s.problem, HasSubstr("1 boundary edges are used by more than 2 triangles"));
}

TEST(MeshBoundary, FaceSharedByThreeTetsLeavesOpenEdges) {
  // A duplicated tet plus a neighbour: face (0,1,2) has three tets, so it is not boundary and
  // its three edges keep only the neighbour's triangle.
  TetMesh m = testing::two_tets();
  m.tets.push_back(m.tets[0]);
  const BoundarySurface s = extract_boundary(m);
  EXPECT_FALSE(s.closed);
  EXPECT_THAT(s.problem, HasSubstr("3 boundary edges are used by 1 triangle"));
  EXPECT_THAT(s.problem, HasSubstr("1 faces are shared by more than 2 tetrahedra"));
}

TEST(MeshBoundary, EmptyMeshHasNoSurface) {
  const BoundarySurface s = extract_boundary(TetMesh{});
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_FALSE(s.closed);
  EXPECT_THAT(s.problem, HasSubstr("no boundary faces"));
}

TEST(MeshBoundary, TwentyThousandTetsInAFewMilliseconds) {
  const TetMesh grid = kuhn_grid(15);  // 20250 tets
  ASSERT_EQ(grid.tets.size(), 20250u);
  const auto start = std::chrono::steady_clock::now();
  const BoundarySurface s = extract_boundary(grid);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(s.closed && s.manifold) << s.problem;
  EXPECT_EQ(s.triangles.size(), 6u * 15u * 15u * 2u);
  RecordProperty("extract_boundary_ms", std::to_string(ms));
  // Generous bound so a loaded CI machine does not flake; typical is a few ms in Release.
  EXPECT_LT(ms, 250.0);
}

}  // namespace
}  // namespace hvss::mesh
