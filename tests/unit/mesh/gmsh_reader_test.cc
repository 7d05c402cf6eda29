#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_loader.h"
#include "common/mesh/mesh_writer.h"
#include "tests/unit/mesh/test_meshes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace hvss::mesh {
namespace {

using ::testing::HasSubstr;

// Expects parse_mesh to throw a MeshError whose message contains every fragment.
void expect_error(const std::string& content, std::initializer_list<const char*> fragments,
                  const char* name = "mem.msh") {
  try {
    (void)parse_mesh(content, name);
    ADD_FAILURE() << "no MeshError for:\n" << content;
  } catch (const MeshError& e) {
    for (const char* f : fragments) EXPECT_THAT(e.what(), HasSubstr(f));
  }
}

// Two tets sharing face (1,2,3) in tags, plus a boundary triangle and a line; node tags are
// sparse and unordered on purpose.
constexpr const char* kV1 = R"($NOD
5
10 0 0 0
20 1 0 0
30 0 1 0
40 0 0 1
50 0 0 -1
$ENDNOD
$ELM
4
1 4 1 1 4 10 20 30 40
2 4 1 1 4 10 30 20 50
3 2 1 1 3 10 20 40
4 1 1 1 2 10 20
$ENDELM
)";

TEST(MeshGmsh, ReadsVersion1) {
  const LoadedMesh m = parse_mesh(kV1, "v1.msh");
  EXPECT_EQ(m.report.format, "msh1");
  EXPECT_EQ(m.mesh.points.size(), 5u);
  ASSERT_EQ(m.mesh.tets.size(), 2u);
  EXPECT_EQ(m.mesh.tets[0], (Tet{0, 1, 2, 3}));
  EXPECT_EQ(m.mesh.tets[1], (Tet{0, 2, 1, 4}));
  ASSERT_EQ(m.mesh.given_triangles.size(), 1u);
  EXPECT_EQ(m.mesh.given_triangles[0], (Triangle{0, 1, 3}));
  EXPECT_EQ(m.report.dropped_non_tet_elements, 1);
  EXPECT_EQ(m.report.reoriented_tets, 0);
  EXPECT_EQ(m.mesh.points[3], Eigen::Vector3d(0, 0, 1));
}

constexpr const char* kV22 = R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
1
3 1 "tissue"
$EndPhysicalNames
$Nodes
5
1 0 0 0
2 1 0 0
3 0 1 0
4 0 0 1
5 0 0 -1
$EndNodes
$Elements
4
1 15 2 0 1 1
2 4 2 1 1 1 2 3 4
3 4 3 1 1 0 1 3 5 2
4 2 2 0 1 1 2 4
$EndElements
$NodeData
1
"t"
$EndNodeData
)";

TEST(MeshGmsh, ReadsVersion22AndSkipsOtherSections) {
  const LoadedMesh m = parse_mesh(kV22, "v22.msh");
  EXPECT_EQ(m.report.format, "msh2");
  EXPECT_EQ(m.mesh.points.size(), 5u);
  ASSERT_EQ(m.mesh.tets.size(), 2u);
  // The second tet (1,3,5,2) is inverted as written; validation swaps its last two nodes.
  EXPECT_EQ(m.mesh.tets[1], (Tet{0, 2, 1, 4}));
  EXPECT_EQ(m.report.reoriented_tets, 1);
  EXPECT_EQ(m.mesh.given_triangles.size(), 1u);
  EXPECT_EQ(m.report.dropped_non_tet_elements, 1);  // the point element (type 15)
}

// Entity blocks with non-contiguous tags, a parametric block and mixed element blocks.
constexpr const char* kV41 = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
1 0 0 1
7 0 0 0 0
1 -1 -1 -1 1 1 1 0 0
$EndEntities
$Nodes
2 5 3 900
0 7 0 1
900
0 0 -1
3 1 1 4
3
700
5
12
0 0 0 0.1 0.2 0.3
1 0 0 0.1 0.2 0.3
0 1 0 0.1 0.2 0.3
0 0 1 0.1 0.2 0.3
$EndNodes
$Elements
3 4 1 9
3 1 4 2
8 3 700 5 12
9 3 5 700 900
1 1 1 1
1 3 700
0 7 15 1
2 900
$EndElements
)";

TEST(MeshGmsh, ReadsVersion41Blocks) {
  const LoadedMesh m = parse_mesh(kV41, "v41.msh");
  EXPECT_EQ(m.report.format, "msh41");
  ASSERT_EQ(m.mesh.points.size(), 5u);
  ASSERT_EQ(m.mesh.tets.size(), 2u);
  EXPECT_EQ(m.report.dropped_non_tet_elements, 2);  // one line, one point
  // Node 900 (index 0) is (0,0,-1); node 3 (index 1) is the origin.
  EXPECT_EQ(m.mesh.points[0], Eigen::Vector3d(0, 0, -1));
  EXPECT_EQ(m.mesh.points[1], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(m.mesh.tets[0], (Tet{1, 2, 3, 4}));
  EXPECT_EQ(m.report.reoriented_tets, 0);
}

TEST(MeshGmsh, Msh41RoundTripIsExact) {
  TetMesh grid = testing::kuhn_grid(2, 0.1);  // 0.1 multiples are not exact in binary
  for (auto& p : grid.points) p += Eigen::Vector3d(1.0 / 3.0, -2e-7, 1e5);
  grid.given_triangles = {{0, 1, 4}};
  const LoadedMesh first = parse_mesh(format_msh41(grid), "grid.msh");
  const LoadedMesh again = parse_mesh(format_msh41(first.mesh), "again.msh");
  EXPECT_EQ(first.report.format, "msh41");
  ASSERT_EQ(again.mesh.points.size(), grid.points.size());
  for (std::size_t i = 0; i < grid.points.size(); ++i) {
    EXPECT_EQ(again.mesh.points[i], grid.points[i]) << i;  // bit-exact
  }
  EXPECT_EQ(again.mesh.tets, first.mesh.tets);
  EXPECT_EQ(again.mesh.given_triangles, grid.given_triangles);
  EXPECT_EQ(again.report.reoriented_tets, 0);  // the first load already repaired them
}

TEST(MeshGmsh, WriteThenLoadFile) {
  const TetMesh grid = testing::kuhn_grid(1);
  const auto path = std::filesystem::temp_directory_path() / "hvss_mesh_test_roundtrip.msh";
  write_msh41(grid, path);
  const LoadedMesh m = load_mesh(path);
  std::filesystem::remove(path);
  EXPECT_EQ(m.mesh.points, grid.points);
  EXPECT_EQ(m.mesh.tets.size(), 6u);
}

TEST(MeshGmsh, ErrorsNameFileLineAndReason) {
  const std::string head = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n";
  const std::string nodes = "1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n";
  const std::string tet = "$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n";
  // Truncated in the middle of the nodes.
  expect_error(head + "1 0 0 0\n2 1 0", {"mem.msh:7:", "unexpected end of file", "truncated"});
  // Bad number, with its line.
  expect_error(head + "1 0 0 0\n2 1 x 0\n", {"mem.msh:7:", "bad number 'x'"});
  // NaN and Inf coordinates.
  expect_error(head + "1 nan 0 0\n", {"mem.msh:6:", "node 1: NaN/Inf coordinate"});
  expect_error(head + "1 0 inf 0\n", {"NaN/Inf coordinate"});
  // Element referencing a node that does not exist.
  expect_error(head + nodes + "$Elements\n1\n7 4 2 0 1 1 2 3 99\n$EndElements\n",
               {"mem.msh:13:", "element 7: node 99 is not defined", "out of range"});
  // Wrong counts, both ways.
  expect_error(head + "1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n" + tet,
               {"mem.msh:9:", "declares 4 nodes but ends after 3"});
  expect_error(head + nodes.substr(0, nodes.size() - 10) + "5 1 1 1\n$EndNodes\n" + tet,
               {"more nodes than the declared 4"});
  // A tet with five nodes.
  expect_error(head + nodes + "$Elements\n1\n1 4 2 0 1 1 2 3 4 4\n$EndElements\n",
               {"element 1: unexpected extra value '4'"});
  // Missing sections and duplicate tags.
  expect_error(head + nodes, {"no $Elements section"});
  expect_error(head + "1 0 0 0\n2 1 0 0\n3 0 1 0\n1 0 0 1\n$EndNodes\n" + tet,
               {"mem.msh:9:", "node tag 1 is defined twice (first at line 6)"});
  expect_error(head + nodes + "$Elements\n2\n5 4 2 0 1 1 2 3 4\n5 4 2 0 1 1 2 4 3\n$EndElements\n",
               {"mem.msh:14:", "element tag 5 is used more than once (also at line 13)"});
  // Unclosed section.
  expect_error(head + nodes + "$Comments\nhello\n", {"section $Comments is not closed"});
}

TEST(MeshGmsh, RejectsUnsupportedVersionsAndBinary) {
  expect_error("$MeshFormat\n3.0 0 8\n$EndMeshFormat\n",
               {"mem.msh:2:", "unsupported Gmsh version '3.0'"});
  expect_error("$MeshFormat\n4.0 0 8\n$EndMeshFormat\n", {"unsupported Gmsh version '4.0'"});
  expect_error("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n", {"binary .msh files are not supported"});
}

TEST(MeshGmsh, HugeDeclaredCountsFailWithoutAllocating) {
  // 2e9 nodes declared in a 60-byte file: must report truncation, not throw bad_alloc.
  expect_error("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2000000000\n1 0 0 0\n",
               {"unexpected end of file", "truncated"});
  expect_error("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n99999999999\n",
               {"declared count 99999999999", "larger than this loader supports"});
  expect_error(
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2000000000 1 2000000000\n"
      "3 1 0 2000000000\n1\n",
      {"truncated"});
  expect_error("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n-3\n", {"negative count -3"});
}

TEST(MeshGmsh, Version41CountMismatch) {
  std::string bad = kV41;
  bad.replace(bad.find("2 5 3 900"), 9, "2 6 3 900");
  expect_error(bad, {"node blocks hold 5 nodes but the header declares 6"});
}

}  // namespace
}  // namespace hvss::mesh
