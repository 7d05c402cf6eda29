#include "common/mesh/tetgen_reader.h"
#include "common/mesh/mesh_error.h"
#include "common/mesh/mesh_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace hvss::mesh {
namespace {

using ::testing::HasSubstr;

// Writes files into a fresh temporary directory and removes it afterwards.
class MeshTetgen : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hvss_tetgen_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

// 1-based, with attributes, boundary markers and comments, as TetGen writes them.
constexpr const char* kNode1 = R"(# bar.node
5 3 1 1
1 0 0 0   7.5 1
2 1 0 0   7.5 1
3 0 1 0   7.5 1
4 0 0 1   7.5 1  # apex
5 0 0 -1  7.5 1
)";
constexpr const char* kEle1 = R"(2 4 1
1 1 2 3 4 3.0
2 1 3 2 5 3.0
# end
)";

TEST_F(MeshTetgen, LoadsFromEitherFileOneBased) {
  write("bar.node", kNode1);
  write("bar.ele", kEle1);
  for (const char* name : {"bar.node", "bar.ele"}) {
    const LoadedMesh m = load_mesh(dir_ / name);
    EXPECT_EQ(m.report.format, "tetgen");
    EXPECT_EQ(m.mesh.points.size(), 5u);
    ASSERT_EQ(m.mesh.tets.size(), 2u);
    EXPECT_EQ(m.mesh.tets[0], (Tet{0, 1, 2, 3}));
    EXPECT_EQ(m.mesh.tets[1], (Tet{0, 2, 1, 4}));
    EXPECT_EQ(m.report.reoriented_tets, 0);
  }
}

TEST(MeshTetgenMemory, ZeroBasedAndTenNodeTets) {
  // Ten-node tets keep their corners; the mid-edge point 4 is then unreferenced and dropped.
  const LoadedMesh m = read_tetgen("5 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n4 0.5 0 0\n",
                                   "z.node", "1 10 0\n0 0 1 2 3 4 4 4 4 4 4\n", "z.ele");
  EXPECT_EQ(m.mesh.tets.size(), 1u);
  EXPECT_EQ(m.mesh.tets[0], (Tet{0, 1, 2, 3}));
}

TEST_F(MeshTetgen, Errors) {
  write("lonely.node", kNode1);
  try {
    (void)load_mesh(dir_ / "lonely.node");
    ADD_FAILURE();
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lonely.ele, which does not exist"));
  }
  EXPECT_THROW((void)parse_mesh(kNode1, "x.node"), MeshError);
  try {
    (void)parse_mesh(kNode1, "x.node");
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), HasSubstr("need both the .node and the .ele file"));
  }
  try {
    (void)read_tetgen(kNode1, "a.node", "1 4 0\n1 1 2 3 9\n", "a.ele");
    ADD_FAILURE();
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a.ele:2: tetrahedron 1: point 9 is not in the .node file"));
  }
  try {
    (void)read_tetgen("2 3 0 0\n1 0 0 0\n", "t.node", "0 4 0\n", "t.ele");
    ADD_FAILURE();
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), HasSubstr("t.node:2: unexpected end of file"));
  }
  try {
    (void)read_tetgen("1 2 0 0\n1 0 0\n", "t.node", "0 4 0\n", "t.ele");
    ADD_FAILURE();
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dimension 2 is not supported"));
  }
}

}  // namespace
}  // namespace hvss::mesh
