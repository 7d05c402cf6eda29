// Several tools on one tissue (multi-seat, loop/simulation.h): a tool that is absent changes
// nothing, two tools pressing far-apart places each feel their own contact, and a tool that
// leaves takes its loads with it.

#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"
#include "tests/support/reduced_size.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <array>

namespace {

using Eigen::Vector3d;
using hvss::loop::Simulation;
using hvss::loop::StepResult;
using hvss::loop::ToolTarget;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

hvss::v1::Scene scene_with(hvss::v1::DeformationMethod d, hvss::v1::ForceMethod f) {
  spdlog::set_level(spdlog::level::warn);
  auto scene = hvss::test::at_test_size(hvss::scene::load_scene(kScene));
  scene.mutable_methods()->set_deformation(d);
  scene.mutable_methods()->set_force(f);
  return scene;
}

hvss::scene::TissueScene tissue_of(const hvss::v1::Scene& scene) {
  return hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
}

// The highest kidney surface node at least 60 mm along x (the bean's long axis) from the
// tumour's top, on the far side of the hilum: a second place to press, far from the first.
Vector3d far_kidney_top(const hvss::scene::TissueScene& t) {
  const Vector3d tumour = hvss::loop::top_of(t, "tumour");
  const auto x = t.model.positions();
  Vector3d best(0, 0, -1e9);
  for (const auto& s : t.surfaces) {
    if (s.object != "kidney") continue;
    for (const auto& tri : s.triangles) {
      for (int v : tri) {
        const Vector3d d = x[v] - tumour;
        if (d.x() <= -0.06 && x[v].z() > best.z()) best = x[v];
      }
    }
  }
  return best;
}

// The paper's pair (contact surface + insert spring, the most stateful methods): a second tool
// that never comes leaves tool 0's run bit for bit what it is alone.
TEST(MultiTool, AbsentToolChangesNothing) {
  const auto scene =
      scene_with(hvss::v1::DEFORMATION_CONTACT_SURFACE, hvss::v1::FORCE_INSERT_SPRING);
  auto t1 = tissue_of(scene);
  const auto path = hvss::loop::press_tumour_path(t1);
  Simulation alone(scene, std::move(t1));
  Simulation pair(scene, tissue_of(scene), 2);
  ASSERT_EQ(pair.tool_count(), 2);
  std::array<ToolTarget, 2> targets;
  std::array<StepResult, 2> out;
  int contact_steps = 0;
  while (alone.time() < 2.5) {
    const Vector3d p = path.position(alone.time() + alone.period());
    const StepResult a = alone.step(p);
    targets = {ToolTarget{p, true}, ToolTarget{Vector3d(0, 0, 1), false}};
    pair.step(targets, out);
    ASSERT_EQ(a.force, out[0].force) << "t=" << a.time;
    ASSERT_EQ(a.contact, out[0].contact);
    EXPECT_FALSE(out[1].contact);
    EXPECT_EQ(out[1].force, Vector3d::Zero());
    contact_steps += a.contact ? 1 : 0;
  }
  EXPECT_GT(contact_steps, 100);  // the run did press the tumour
}

// Tool 0 presses the tumour while tool 1 presses the far end of the kidney. Each feels its own
// contact, and which seat a tool sits in does not matter: swapping the two tools swaps the results.
// (Their forces are coupled through the shared, soft kidney — pressing its far end tilts the body
// about the hilum and changes the tumour's force by a large fraction of itself — so no test
// compares tool 0 with its run alone.)
TEST(MultiTool, TwoToolsPressTwoPlacesAndSeatsAreInterchangeable) {
  const auto scene = scene_with(hvss::v1::DEFORMATION_PENALTY, hvss::v1::FORCE_PENALTY);
  auto t1 = tissue_of(scene);
  const auto path0 = hvss::loop::press_tumour_path(t1);
  const Vector3d far = far_kidney_top(t1);
  ASSERT_GT(far.z(), -1e8);
  const auto path1 = hvss::loop::press_tumour(far + Vector3d(0, 0, 0.02), far, t1.tool.radius);
  Simulation ab(scene, std::move(t1), 2);
  Simulation ba(scene, tissue_of(scene), 2);
  std::array<ToolTarget, 2> targets;
  std::array<StepResult, 2> out_ab, out_ba;
  double peak0_up = 0, peak1_up = 0;
  while (ab.time() < 3.0) {  // through the press and the stroke
    const double t = ab.time() + ab.period();
    targets = {ToolTarget{path0.position(t), true}, ToolTarget{path1.position(t), true}};
    ab.step(targets, out_ab);
    std::swap(targets[0], targets[1]);
    ba.step(targets, out_ba);
    ASSERT_TRUE(out_ab[0].finite && out_ab[1].finite) << "t=" << t;
    ASSERT_NEAR((out_ab[0].force - out_ba[1].force).norm(), 0, 1e-12) << "t=" << t;
    ASSERT_NEAR((out_ab[1].force - out_ba[0].force).norm(), 0, 1e-12) << "t=" << t;
    peak0_up = std::max(peak0_up, out_ab[0].force.z());
    peak1_up = std::max(peak1_up, out_ab[1].force.z());
  }
  EXPECT_GT(peak0_up, 0.05);  // each tool pressed its place and was pushed back out of it
  EXPECT_GT(peak1_up, 0.05);
}

// A tool that leaves mid-press (its client vanished) takes its loads with it: the tissue it held
// springs back, and when it returns it starts afresh where it is.
TEST(MultiTool, LeavingToolReleasesTheTissue) {
  const auto scene = scene_with(hvss::v1::DEFORMATION_PENALTY, hvss::v1::FORCE_PENALTY);
  auto tissue = tissue_of(scene);
  const Vector3d far = far_kidney_top(tissue);
  const double r = tissue.tool.radius;
  const Vector3d pressed = far + Vector3d(0, 0, r - 0.003);  // 3 mm into the kidney
  Simulation sim(scene, std::move(tissue), 2);
  std::array<ToolTarget, 2> targets{ToolTarget{sim.tissue().tool.start, false},
                                    ToolTarget{far + Vector3d(0, 0, r + 0.001), true}};
  std::array<StepResult, 2> out;
  auto max_displacement = [&] {
    const auto& m = sim.tissue().model;
    double d = 0;
    for (int i = 0; i < m.node_count(); ++i) {
      d = std::max(d, (m.positions()[i] - m.rest_positions()[i]).norm());
    }
    return d;
  };
  for (int i = 0; i < 250; ++i) {  // 1 s: move in slowly and press
    const double s = std::min(1.0, i / 200.0);
    targets[1].centre = (1 - s) * (far + Vector3d(0, 0, r + 0.001)) + s * pressed;
    sim.step(targets, out);
  }
  ASSERT_TRUE(out[1].contact);
  ASSERT_GT(out[1].force.z(), 0.02);
  const double pressed_displacement = max_displacement();
  ASSERT_GT(pressed_displacement, 0.001);

  targets[1].present = false;  // the seat's client is gone
  for (int i = 0; i < 500; ++i) {
    sim.step(targets, out);
    ASSERT_EQ(out[1].force, Vector3d::Zero());
    ASSERT_FALSE(out[1].contact);
  }
  EXPECT_LT(max_displacement(), 0.05 * pressed_displacement);

  targets[1] = {pressed, true};  // back, already 3 mm deep: the first step finds the contact
  sim.step(targets, out);
  EXPECT_TRUE(out[1].contact);
  EXPECT_GT(out[1].force.z(), 0.0);
  EXPECT_TRUE(out[1].force.allFinite());
}

}  // namespace
