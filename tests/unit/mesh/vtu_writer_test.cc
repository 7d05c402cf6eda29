// format_vtu / write_vtu (common/mesh/mesh_writer.h): what hvss-observe's ParaView frames hold,
// read back with the project's own reader bit-exact, and refused when inconsistent.

#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_writer.h"
#include "common/mesh/vtu_reader.h"

#include <gtest/gtest.h>

#include <vector>

namespace hvss::mesh {
namespace {

const std::vector<double> kPositions{0, 0, 0, 0.1, 0,       0,    0,     0.1,
                                     0, 0, 0, 0.1, 1.0 / 3, 2e-7, -0.025};
const std::vector<Tet> kTets{{0, 1, 2, 3}, {1, 2, 3, 4}};
const std::vector<Triangle> kTriangles{{0, 2, 1}, {1, 2, 4}};

TEST(VtuWriter, RoundTripsPointsAndCellsExactly) {
  const std::vector<double> disp(kPositions.size(), 1e-3);
  const std::string text = format_vtu({kPositions, kTets, kTriangles, disp});
  const auto loaded = read_vtu(text, "frame.vtu");
  ASSERT_EQ(loaded.mesh.points.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(loaded.mesh.points[i][c], kPositions[3 * i + c]);
  }
  EXPECT_EQ(loaded.mesh.tets, kTets);
  EXPECT_EQ(loaded.mesh.given_triangles, kTriangles);
  EXPECT_NE(text.find("Name=\"displacement\""), std::string::npos);
}

TEST(VtuWriter, SurfaceOnlyAndNoPointData) {
  const auto loaded = read_vtu(format_vtu({kPositions, {}, kTriangles, {}}), "surface.vtu");
  EXPECT_TRUE(loaded.mesh.tets.empty());
  EXPECT_EQ(loaded.mesh.given_triangles, kTriangles);
}

TEST(VtuWriter, RefusesInconsistentInput) {
  const std::vector<double> two_and_a_bit{0, 0, 0, 1, 1, 1, 2};
  EXPECT_THROW(format_vtu({two_and_a_bit, {}, {}, {}}), MeshError);
  const std::vector<Tet> bad{{0, 1, 2, 5}};
  EXPECT_THROW(format_vtu({kPositions, bad, {}, {}}), MeshError);
  const std::vector<double> short_disp(3, 0.0);
  EXPECT_THROW(format_vtu({kPositions, kTets, {}, short_disp}), MeshError);
}

TEST(VtuWriter, WriteFailsOnAnUnwritablePath) {
  EXPECT_THROW(write_vtu({kPositions, kTets, {}, {}}, "/nonexistent-dir/frame.vtu"), MeshError);
}

}  // namespace
}  // namespace hvss::mesh
