// The paper's scene as the server builds it: at rest it stays at rest (bindings and fixed
// regions start unstretched), the hilum holds, the tumour is tied to the kidney, and a press
// along the built-in path deforms the tissue and lets it return to rest.

#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"
#include "server/scene/tissue_scene.h"
#include "tests/support/reduced_size.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

namespace {

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

double max_displacement(const hvss::tissue::MassPointModel& m) {
  double d = 0;
  for (int i = 0; i < m.node_count(); ++i) {
    d = std::max(d, (m.positions()[i] - m.rest_positions()[i]).norm());
  }
  return d;
}

class KidneyScene : public testing::Test {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    scene_ = hvss::test::at_test_size(hvss::scene::load_scene(kScene));
    scene_.mutable_methods()->set_deformation(hvss::v1::DEFORMATION_PENALTY);
    scene_.mutable_methods()->set_force(hvss::v1::FORCE_PENALTY);
  }
  hvss::v1::Scene scene_;
};

TEST_F(KidneyScene, RestStaysAtRest) {
  auto tissue = hvss::scene::build_tissue_scene(scene_, hvss::scene::load_scene_meshes(scene_));
  const Eigen::Vector3d start = tissue.tool.start;
  hvss::loop::Simulation sim(scene_, std::move(tissue));
  for (int i = 0; i < 100; ++i) {
    const auto r = sim.step(start);
    ASSERT_FALSE(r.contact);
  }
  EXPECT_LT(max_displacement(sim.tissue().model), 1e-7);  // 0.1 um after 0.2 s
}

TEST_F(KidneyScene, BoundaryConditionsAndBindings) {
  const auto meshes = hvss::scene::load_scene_meshes(scene_);
  const auto tissue = hvss::scene::build_tissue_scene(scene_, meshes);
  int fixed = 0;
  for (int i = 0; i < tissue.model.node_count(0); ++i) fixed += tissue.model.is_fixed(i) ? 1 : 0;
  EXPECT_GT(fixed, 20);  // the hilum box holds the hilum's surface nodes
  for (int i = 0; i < tissue.model.node_count(1); ++i) {
    EXPECT_FALSE(
        tissue.model.is_fixed(tissue.model.node_offset(1) + i));  // tumour held by springs only
  }
  ASSERT_EQ(tissue.surfaces.size(), 2u);
  EXPECT_EQ(tissue.surfaces[0].object, "kidney");
  EXPECT_EQ(tissue.surfaces[1].object, "tumour");
}

TEST_F(KidneyScene, PressDeformsAndReleaseReturnsToRest) {
  auto tissue = hvss::scene::build_tissue_scene(scene_, hvss::scene::load_scene_meshes(scene_));
  const auto path = hvss::loop::press_tumour_path(tissue);
  hvss::loop::Simulation sim(scene_, std::move(tissue));
  double peak_displacement = 0, peak_force_z = 0;
  while (sim.time() < path.duration() + 1.0) {
    const auto r = sim.step(path.position(sim.time() + sim.period()));
    ASSERT_TRUE(r.finite) << "t=" << r.time;
    ASSERT_TRUE(r.force.allFinite());
    peak_force_z = std::max(peak_force_z, r.force.z());
    peak_displacement = std::max(peak_displacement, max_displacement(sim.tissue().model));
    // Penalty force pushes the tool out of the tissue: never into it (z up at the tumour top).
    if (r.contact) {
      EXPECT_GT(r.force.z(), -1e-9) << "t=" << r.time;
    }
  }
  EXPECT_GT(peak_displacement, 0.003);  // the 5 mm press moves the tissue by millimetres
  EXPECT_GT(peak_force_z, 0.05);
  EXPECT_LT(max_displacement(sim.tissue().model), 0.01 * peak_displacement);
}

// The scene says which collision pairs matter (tool.touches): an object it does not name is never
// tested, so the tool passes through it; the named one is pressed as before.
TEST_F(KidneyScene, OnlyTheToolPairsTheSceneNamesAreTested) {
  auto run = [&](const std::string& touches) {
    hvss::v1::Scene scene = scene_;
    scene.mutable_tool()->add_touches(touches);
    auto tissue = hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
    EXPECT_EQ(tissue.surfaces[0].tool_contact, touches == "kidney");
    EXPECT_EQ(tissue.surfaces[1].tool_contact, touches == "tumour");
    const auto path = hvss::loop::press_tumour_path(tissue);
    hvss::loop::Simulation sim(scene, std::move(tissue));
    int contacts = 0;
    while (sim.time() < 2.5) contacts += sim.step(path.position(sim.time() + sim.period())).contact;
    return std::pair(contacts, max_displacement(sim.tissue().model));
  };
  const auto [kidney_contacts, kidney_moved] = run("kidney");  // the path presses the tumour only
  EXPECT_EQ(kidney_contacts, 0);
  EXPECT_EQ(kidney_moved, 0.0);
  const auto [tumour_contacts, tumour_moved] = run("tumour");
  EXPECT_GT(tumour_contacts, 50);
  EXPECT_GT(tumour_moved, 1e-3);
}

}  // namespace
