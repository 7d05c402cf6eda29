// The press_tumour path from a scene's meshes alone (common/scene/press_path.h, what hvss-client's
// hand follows) equals the one the server builds from its simulation (server/loop/press_path.h,
// what the offline run follows), waypoint for waypoint.

#include "common/scene/press_path.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/scene/tissue_scene.h"

#include <gtest/gtest.h>

#include <string>

namespace {

class PressPath : public ::testing::TestWithParam<std::string> {};

TEST_P(PressPath, FromTheMeshesEqualsTheServersFromItsSimulation) {
  const auto scene =
      hvss::scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/" + GetParam());
  const auto meshes = hvss::scene::load_scene_meshes(scene);
  const auto client = hvss::scene::press_tumour_path(scene, meshes);
  const auto server = hvss::loop::press_tumour_path(hvss::scene::build_tissue_scene(scene, meshes));
  ASSERT_EQ(client.waypoints().size(), server.waypoints().size());
  for (std::size_t i = 0; i < client.waypoints().size(); ++i) {
    EXPECT_EQ(client.waypoints()[i].time, server.waypoints()[i].time) << i;
    EXPECT_EQ(client.waypoints()[i].position, server.waypoints()[i].position) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, PressPath,
                         ::testing::Values("kidney_tumor.pbtxt", "kidney_tumor_fem.pbtxt"),
                         [](const auto& info) {
                           std::string n = info.param.substr(0, info.param.find('.'));
                           return n;
                         });

TEST(PressPathCommon, NoTumourIsAClearError) {
  hvss::v1::Scene scene;
  hvss::scene::SceneMeshes meshes;
  EXPECT_THROW(hvss::scene::press_tumour_path(scene, meshes), std::runtime_error);
  EXPECT_THROW(hvss::scene::highest_point({}, {}), std::invalid_argument);
}

}  // namespace
