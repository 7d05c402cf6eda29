// split_pinched_vertices: the repair of vertices where parts of a mesh meet at one point.

#include "common/mesh/pinched_vertices.h"

#include "common/mesh/boundary_surface.h"
#include "common/mesh/mesh_loader.h"
#include "tests/unit/mesh/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

namespace hvss::mesh {
namespace {

std::set<std::array<Index, 3>> sorted_faces(const std::vector<Triangle>& triangles) {
  std::set<std::array<Index, 3>> out;
  for (Triangle t : triangles) {
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

TEST(MeshPinchedVertices, CubesMeetingAtACornerGetOneCornerEach) {
  TetMesh m = testing::unit_cubes({{0, 0, 0}, {1, 1, 1}});
  ASSERT_EQ(m.points.size(), 15u);  // 8 + 8, one shared
  ASSERT_FALSE(extract_boundary(m).manifold);
  const Index shared = static_cast<Index>(
      std::find(m.points.begin(), m.points.end(), Eigen::Vector3d(1, 1, 1)) - m.points.begin());
  m.given_triangles = extract_boundary(m).triangles;

  const PinchRepair r = split_pinched_vertices(m);

  EXPECT_EQ(r.split, std::vector<Index>{shared});
  EXPECT_EQ(r.added_points, 1);
  EXPECT_EQ(r.pieces_before, 1);  // joined by the corner
  EXPECT_EQ(r.pieces_after, 2);
  ASSERT_EQ(m.points.size(), 16u);
  EXPECT_EQ(m.points[15], Eigen::Vector3d(1, 1, 1));
  // Each cube's six tetrahedra use one copy of the corner: the first cube keeps the original.
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const bool has_original = std::ranges::count(m.tets[t], shared) == 1;
    const bool has_copy = std::ranges::count(m.tets[t], Index{15}) == 1;
    EXPECT_EQ(has_original, t < 6) << "tet " << t;
    EXPECT_EQ(has_copy, t >= 6) << "tet " << t;
  }
  const BoundarySurface s = extract_boundary(m);
  EXPECT_TRUE(s.closed && s.manifold) << s.problem;
  EXPECT_EQ(s.components, 2);
  // The given triangles followed their tetrahedra: they are the new boundary.
  EXPECT_EQ(sorted_faces(m.given_triangles), sorted_faces(s.triangles));
}

TEST(MeshPinchedVertices, ManifoldMeshIsUntouched) {
  TetMesh m = testing::kuhn_grid(3);
  const TetMesh before = m;
  const PinchRepair r = split_pinched_vertices(m);
  EXPECT_TRUE(r.split.empty());
  EXPECT_EQ(r.added_points, 0);
  EXPECT_EQ(r.pieces_before, 1);
  EXPECT_EQ(r.pieces_after, 1);
  EXPECT_EQ(m.points, before.points);
  EXPECT_EQ(m.tets, before.tets);
}

TEST(MeshPinchedVertices, CubesSharingAnEdgeAreSplitAtBothEnds) {
  // Cubes sharing one edge: their tetrahedra around each of its two vertices form two fans, so
  // both vertices are split, and with them the edge; the surface is then manifold.
  TetMesh m = testing::unit_cubes({{0, 0, 0}, {1, 1, 0}});
  ASSERT_FALSE(extract_boundary(m).closed);
  const PinchRepair r = split_pinched_vertices(m);
  EXPECT_EQ(r.split.size(), 2u);
  const BoundarySurface s = extract_boundary(m);
  EXPECT_TRUE(s.closed && s.manifold) << s.problem;
}

// The real meshes of ${HVSS_SHARED_DIR}/meshes/sofa whose surfaces are pinched: the raptor has
// one vertex where two parts meet at a point (split) and six where its surface touches itself
// around connected tetrahedra (kept); the bunny only the latter kind.
struct SofaPinches {
  const char* file;
  int pinched_before, split, pinched_after;
};
class MeshPinchedSofa : public ::testing::TestWithParam<SofaPinches> {};

TEST_P(MeshPinchedSofa, RepairLeavesAWatertightSurfaceAroundTheSameVolume) {
  const auto dir = std::filesystem::path(HVSS_SHARED_DIR) / "meshes" / "sofa";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "SOFA meshes not found in " << dir;
  const SofaPinches e = GetParam();
  TetMesh m = load_mesh(dir / e.file).mesh;
  ASSERT_EQ(extract_boundary(m).pinched_vertices, e.pinched_before) << e.file;
  const std::size_t points = m.points.size();
  const double volume = testing::total_volume(m);

  const PinchRepair r = split_pinched_vertices(m);

  EXPECT_EQ(r.split.size(), static_cast<std::size_t>(e.split)) << e.file;
  EXPECT_EQ(m.points.size(), points + static_cast<std::size_t>(r.added_points));
  EXPECT_EQ(r.pieces_after, r.pieces_before) << e.file << ": no part hung on a split point alone";
  const BoundarySurface s = extract_boundary(m);
  EXPECT_TRUE(s.watertight) << e.file << ": " << s.problem;
  EXPECT_EQ(s.pinched_vertices, e.pinched_after) << e.file;
  double enclosed = 0;
  for (const Triangle& t : s.triangles) {
    enclosed +=
        signed_volume(Eigen::Vector3d::Zero(), m.points[t[0]], m.points[t[1]], m.points[t[2]]);
  }
  EXPECT_NEAR(enclosed, volume, 1e-9 * volume) << e.file;
  EXPECT_NEAR(testing::total_volume(m), volume, 1e-12 * volume) << e.file;
}

INSTANTIATE_TEST_SUITE_P(Sofa, MeshPinchedSofa,
                         ::testing::Values(SofaPinches{"Bunny.vtk", 2, 0, 2},
                                           SofaPinches{"raptorTetra_19409.vtu", 7, 1, 6}),
                         [](const auto& info) {  // the file: Bunny_vtk, raptorTetra_19409_vtu
                           std::string name = info.param.file;
                           for (char& c : name) c = c == '.' ? '_' : c;
                           return name;
                         });

}  // namespace
}  // namespace hvss::mesh
