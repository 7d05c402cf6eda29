// load_scene_meshes: an object whose parts meet at a point loads with the repair reported; one
// whose surface is not watertight is refused, naming the object, the file and the reason.

#include "common/scene/scene_meshes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>

#include "common/mesh/mesh_writer.h"
#include "common/scene/scene_error.h"
#include "tests/unit/mesh/test_meshes.h"

namespace hvss::scene {
namespace {

using ::testing::HasSubstr;

class SceneMeshesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hvss_scene_meshes_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    mesh::write_msh41(mesh::testing::kuhn_grid(1), dir_ / "tool.msh");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  v1::Scene scene_with(const mesh::TetMesh& object) const {
    mesh::write_msh41(object, dir_ / "object.msh");
    v1::Scene s;
    v1::DeformableObject* o = s.add_objects();
    o->set_name("organ");
    o->set_mesh((dir_ / "object.msh").string());
    o->set_mesh_scale(0.01);
    s.mutable_tool()->set_name("tool");
    s.mutable_tool()->set_mesh((dir_ / "tool.msh").string());
    s.mutable_tool()->set_mesh_scale(0.001);
    return s;
  }

  std::filesystem::path dir_;
};

TEST_F(SceneMeshesTest, PartsMeetingAtAPointAreSplitAndReported) {
  const mesh::TetMesh m = mesh::testing::unit_cubes({{0, 0, 0}, {1, 1, 1}});  // share (1, 1, 1)
  ASSERT_EQ(m.points.size(), 15u);
  const SceneMeshes loaded = load_scene_meshes(scene_with(m));
  const MeshedObject& o = loaded.objects.front();
  EXPECT_EQ(o.mesh.points.size(), 16u);
  EXPECT_TRUE(o.surface.manifold) << o.surface.problem;
  EXPECT_THAT(
      o.report.warnings,
      ::testing::Contains(HasSubstr(
          "1 vertices where parts of the mesh meet at a point were split (1 points added")));
}

TEST_F(SceneMeshesTest, AFaceOfThreeTetrahedraIsRefusedWithTheReason) {
  mesh::TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.2, 0.2, 1}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}};  // face (0, 1, 2) in all three
  try {
    (void)load_scene_meshes(scene_with(m));
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("object 'organ'")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr("object.msh")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr("not closed and consistently oriented")) << e.what();
  } catch (const std::exception& e) {
    FAIL() << "not a SceneError: " << e.what();
  }
}

}  // namespace
}  // namespace hvss::scene
