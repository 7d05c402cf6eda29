// The SOFA meshes in ${HVSS_SHARED_DIR}/meshes/sofa: real files nobody here wrote. Counts are
// the README's unless a comment says why they differ.

#include "common/mesh/boundary_surface.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_loader.h"
#include "tests/unit/mesh/test_meshes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace hvss::mesh {
namespace {

using ::testing::HasSubstr;

class MeshSofa : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(HVSS_SHARED_DIR) / "meshes" / "sofa";
    if (!std::filesystem::is_directory(dir_)) {
      GTEST_SKIP() << "SOFA meshes not found in " << dir_ << " (set HVSS_SHARED_DIR)";
    }
  }

  struct Expect {
    const char* file;
    const char* format;
    std::size_t points;
    std::size_t tets;
  };

  // Loads, checks counts, and checks the boundary encloses the tet volume with outward normals.
  LoadedMesh check(const Expect& e) {
    const LoadedMesh m = load_mesh(dir_ / e.file);
    EXPECT_EQ(m.report.format, e.format) << e.file;
    EXPECT_EQ(m.mesh.points.size(), e.points) << e.file;
    EXPECT_EQ(m.mesh.tets.size(), e.tets) << e.file;
    const BoundarySurface s = extract_boundary(m.mesh);
    EXPECT_TRUE(s.closed) << e.file << ": " << s.problem;
    double enclosed = 0;
    for (const Triangle& t : s.triangles) {
      enclosed += signed_volume(Eigen::Vector3d::Zero(), m.mesh.points[t[0]], m.mesh.points[t[1]],
                                m.mesh.points[t[2]]);
    }
    const double volume = testing::total_volume(m.mesh);
    EXPECT_GT(volume, 0) << e.file;
    EXPECT_NEAR(enclosed, volume, 1e-9 * volume) << e.file;
    return m;
  }

  std::string error_of(const char* file) {
    try {
      (void)load_mesh(dir_ / file);
    } catch (const MeshError& e) {
      return e.what();
    }
    return "no error";
  }

  std::filesystem::path dir_;
};

TEST_F(MeshSofa, Liver) {
  const LoadedMesh m = check({"liver.msh", "msh1", 181, 596});
  EXPECT_EQ(m.report.reoriented_tets, 0);
  EXPECT_TRUE(extract_boundary(m.mesh).manifold);
}

TEST_F(MeshSofa, Liver2MixedElements) {
  // 71 lines dropped; its 860 surface triangles are kept and cover exactly the boundary.
  const LoadedMesh m = check({"liver2.msh", "msh1", 507, 1493});
  EXPECT_EQ(m.report.dropped_non_tet_elements, 71);
  EXPECT_EQ(m.mesh.given_triangles.size(), 860u);
  EXPECT_EQ(extract_boundary(m.mesh).triangles.size(), 860u);
}

TEST_F(MeshSofa, CubeLowRes) {
  const LoadedMesh m = check({"cube_low_res.msh", "msh2", 26, 44});
  const BoundarySurface s = extract_boundary(m.mesh);
  EXPECT_TRUE(s.manifold);
  EXPECT_EQ(s.components, 1);
  EXPECT_NEAR(testing::total_volume(m.mesh), 7.0 * 7.0 * 7.0, 1e-3);  // cube of edge 7
}

TEST_F(MeshSofa, BunnyIsXmlDespiteItsName) {
  const LoadedMesh m = check({"Bunny.vtk", "vtu", 1911, 5897});
  // The real bunny surface touches itself at 2 vertices: closed but not manifold.
  const BoundarySurface s = extract_boundary(m.mesh);
  EXPECT_FALSE(s.manifold);
  EXPECT_THAT(s.problem, HasSubstr("2 vertices join separate surface sheets"));
}

TEST_F(MeshSofa, Armadillo) {
  // The README gives no point count; all 1446 points of the file are used.
  check({"Armadillo_Tetra_4406.vtu", "vtu", 1446, 4406});
}

TEST_F(MeshSofa, Raptor) {
  // The file declares 5992 points but two of them belong to no tetrahedron; they are dropped
  // (checked independently: the connectivity references 5990 distinct points).
  const LoadedMesh m = check({"raptorTetra_19409.vtu", "vtu", 5990, 19409});
  EXPECT_EQ(m.report.dropped_points, 2);
}

TEST_F(MeshSofa, BrokenArmadilloFailsClearly) {
  // It declares NumberOfPoints="1445" (the data holds 1446) and 4407 cells for 4406.
  EXPECT_THAT(error_of("Armadillo_Tetra_4406_for_test_broken.vtu"),
              HasSubstr("Armadillo_Tetra_4406_for_test_broken.vtu:5: Points DataArray has 4338 "
                        "values but NumberOfPoints=1445 needs 4335 (wrong counts)"));
}

TEST_F(MeshSofa, SixTetraBadFailsClearly) {
  // Every element of this file carries tag 44. Its geometry is valid: none of the six tets is
  // degenerate (SOFA uses it for its tet *quality* check) and one is inverted, which would be
  // reoriented; the duplicate tags are what makes it an invalid Gmsh file.
  EXPECT_THAT(error_of("6_tetra_bad.msh"),
              HasSubstr("6_tetra_bad.msh:27: element tag 44 is used more than once"));
}

TEST_F(MeshSofa, SixTetraBadGeometryWithUniqueTags) {
  // The same elements renumbered: loads, repairs the inverted tet, and its tets touch only at
  // vertices and edges, which the boundary reports.
  std::ifstream is(dir_ / "6_tetra_bad.msh");
  std::string text;
  int tag = 0;
  for (std::string line; std::getline(is, line);) {
    text += line.starts_with("44 4 ") ? std::to_string(++tag) + line.substr(2) : line;
    text += '\n';
  }
  ASSERT_EQ(tag, 6);
  const LoadedMesh m = parse_mesh(text, "6_tetra_renumbered.msh");
  EXPECT_EQ(m.mesh.tets.size(), 6u);
  EXPECT_EQ(m.mesh.points.size(), 17u);
  EXPECT_EQ(m.report.reoriented_tets, 1);
  const BoundarySurface s = extract_boundary(m.mesh);
  EXPECT_EQ(s.triangles.size(), 24u);  // no face is shared
  EXPECT_FALSE(s.manifold);
  EXPECT_FALSE(s.problem.empty());
}

}  // namespace
}  // namespace hvss::mesh
