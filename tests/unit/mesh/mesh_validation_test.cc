#include "common/mesh/mesh_validation.h"

#include "common/mesh/mesh_error.h"
#include "tests/unit/mesh/test_meshes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hvss::mesh {
namespace {

using ::testing::HasSubstr;
using testing::two_tets;

std::string error_of(TetMesh mesh) {
  try {
    (void)validate_and_repair(mesh, "m.msh");
  } catch (const MeshError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MeshValidation, ValidMeshIsUntouched) {
  TetMesh m = two_tets();
  const TetMesh before = m;
  const LoadReport r = validate_and_repair(m, "m");
  EXPECT_EQ(r.reoriented_tets, 0);
  EXPECT_EQ(r.dropped_points, 0);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(m.tets, before.tets);
}

TEST(MeshValidation, ReorientsInvertedTets) {
  TetMesh m = two_tets();
  std::swap(m.tets[1][0], m.tets[1][1]);
  const LoadReport r = validate_and_repair(m, "m");
  EXPECT_EQ(r.reoriented_tets, 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("reoriented 1 inverted"));
  for (const Tet& t : m.tets) {
    EXPECT_GT(signed_volume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]), 0);
  }
}

TEST(MeshValidation, DropsUnreferencedPointsAndRemaps) {
  TetMesh m = two_tets();
  // Unused points at the front and in the middle; one triangle uses a dropped point.
  m.points.insert(m.points.begin(), Eigen::Vector3d(9, 9, 9));
  m.points.insert(m.points.begin() + 3, Eigen::Vector3d(8, 8, 8));
  m.tets = {{1, 2, 4, 5}, {1, 4, 2, 6}};
  m.given_triangles = {{1, 2, 5}, {1, 3, 5}};
  const Eigen::Vector3d apex = m.points[5];
  const LoadReport r = validate_and_repair(m, "m");
  EXPECT_EQ(r.dropped_points, 2);
  EXPECT_EQ(m.points.size(), 5u);
  EXPECT_EQ(m.tets[0], (Tet{0, 1, 2, 3}));
  EXPECT_EQ(m.tets[1], (Tet{0, 2, 1, 4}));
  EXPECT_EQ(m.points[3], apex);
  ASSERT_EQ(m.given_triangles.size(), 1u);
  EXPECT_EQ(m.given_triangles[0], (Triangle{0, 1, 3}));
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("dropped 2 unreferenced points and 1 triangles"));
}

TEST(MeshValidation, Errors) {
  TetMesh m = two_tets();
  m.tets[1][3] = 17;
  EXPECT_THAT(error_of(m), HasSubstr("m.msh: tet 1: node index 17 out of range (5 points)"));

  m = two_tets();
  m.tets[0][0] = -1;
  EXPECT_THAT(error_of(m), HasSubstr("tet 0: node index -1 out of range"));

  m = two_tets();
  m.given_triangles = {{0, 1, 5}};
  EXPECT_THAT(error_of(m), HasSubstr("triangle 0: node index 5 out of range"));

  m = two_tets();
  m.points[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of(m), HasSubstr("point 2: NaN/Inf coordinate"));
  m.points[2].y() = std::numeric_limits<double>::infinity();
  EXPECT_THAT(error_of(m), HasSubstr("point 2: NaN/Inf coordinate"));

  m = two_tets();
  m.points[4] = {0.5, 0.5, 0};  // apex of tet 1 moved into the shared face: flat
  EXPECT_THAT(error_of(m), HasSubstr("tet 1 is degenerate"));

  m = two_tets();
  m.points.push_back(m.points[0]);
  m.tets.push_back({0, 5, 1, 2});  // repeated point: zero volume
  m.tets.push_back({0, 1, 2, 2});
  EXPECT_THAT(error_of(m), HasSubstr("tet 2 is degenerate (volume 0"));
  EXPECT_THAT(error_of(m), HasSubstr("1 more degenerate tets"));

  EXPECT_THAT(error_of(TetMesh{}), HasSubstr("m.msh: the mesh has no tetrahedra"));
}

TEST(MeshValidation, ThinButRealTetIsNotDegenerate) {
  // Ratio volume / longest_edge^3 of about 6e-6: a poor sliver, but a valid element.
  TetMesh m = two_tets();
  m.points[3] = {0, 0, 1e-4};
  m.points[4] = {0, 0, -1e-4};
  EXPECT_NO_THROW((void)validate_and_repair(m, "m"));
  // Two hundred times thinner it is flat at this scale.
  m.points[3] = {0, 0, 5e-7};
  EXPECT_THAT(error_of(m), HasSubstr("tet 0 is degenerate"));
}

}  // namespace
}  // namespace hvss::mesh
