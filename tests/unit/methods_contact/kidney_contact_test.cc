// The paper's scene with the contact-surface deformation: along the built-in press_tumour path no
// tissue node or face penetrates the tool at the end of any server step; the cost of the methods'
// own work (resolution, consistent depth) on the kidney is reported.

#include "server/deformation/contact_surface.h"
#include "server/deformation/penalty_contact.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"
#include "server/scene/scene_loader.h"
#include "server/scene/scene_meshes.h"
#include "tests/support/reduced_size.h"
#include "tests/unit/methods_contact/block_fixture.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>

namespace {

TEST(KidneyContactSurface, NoPenetrationAfterAnyStep) {
  spdlog::set_level(spdlog::level::warn);
  auto scene = hvss::test::at_test_size(
      hvss::scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt"));
  scene.mutable_methods()->set_deformation(hvss::v1::DEFORMATION_CONTACT_SURFACE);
  scene.mutable_methods()->set_force(hvss::v1::FORCE_PENALTY);
  auto tissue = hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
  Eigen::Vector3d top(0, 0, -1e9);
  for (const auto& s : tissue.surfaces) {
    if (s.object != "tumour") continue;
    for (const auto& tri : s.triangles) {
      for (auto v : tri) {
        if (tissue.model.positions()[v].z() > top.z()) top = tissue.model.positions()[v];
      }
    }
  }
  const auto path = hvss::loop::press_tumour(tissue.tool.start, top, tissue.tool.radius);
  hvss::loop::Simulation sim(scene, std::move(tissue));
  double worst = -1, deepest_before = 0, peak_displacement = 0;
  int contact_steps = 0;
  const int steps = static_cast<int>(path.duration() / sim.period());
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector3d c = path.position(i * sim.period());
    const auto r = sim.step(c);
    ASSERT_TRUE(r.finite) << i;
    contact_steps += r.contact ? 1 : 0;
    deepest_before = std::max(deepest_before, r.penetration);
    worst = std::max(worst, hvss::contact_testing::brute_penetration(sim.tissue(), c).max());
    const auto& m = sim.tissue().model;
    for (int n = 0; n < m.node_count(); ++n) {
      peak_displacement =
          std::max(peak_displacement, (m.positions()[n] - m.rest_positions()[n]).norm());
    }
  }
  std::printf(
      "kidney press_tumour, contact surface: %d contact steps, penetration found by the "
      "preprocessing up to %.1f um, after the step %.2e m (< 0: clear), peak tissue "
      "displacement %.2f mm\n",
      contact_steps, deepest_before * 1e6, worst, peak_displacement * 1e3);
  EXPECT_GT(contact_steps, 100);
  EXPECT_GT(peak_displacement, 0.002);  // the tumour is pressed in, not merely touched
  EXPECT_LE(worst, hvss::deformation::ContactSurfaceOptions{}.tolerance);
}

// Cost of the methods' own work on the kidney at a pressed state: resolution (contact surface,
// per call; the server calls it twice per step) and the consistent-depth penalty contact.
TEST(KidneyContactSurface, MethodCost) {
  spdlog::set_level(spdlog::level::warn);
  auto scene = hvss::scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt");
  auto t = hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
  Eigen::Vector3d top(0, 0, -1e9);
  for (const auto& p : t.model.positions()) {
    if (p.z() > top.z()) top = p;
  }
  const Eigen::Vector3d c = top + Eigen::Vector3d(0, 0, t.tool.radius - 0.002);
  const auto frame = hvss::contact_testing::frame_at(t, c);
  ASSERT_TRUE(frame.in_contact());
  const auto time_us = [](auto&& f, int n) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f();
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
               .count() /
           n;
  };
  int colliding = 0;
  const double penalty_us = time_us(
      [&] {
        colliding = static_cast<int>(
            hvss::deformation::penalty_contact(frame, t.model.positions(), 300).node_forces.size());
      },
      200);
  hvss::deformation::ContactResolution first;
  const double resolve_first_us =
      time_us([&] { first = hvss::deformation::resolve_onto_tool(frame, t.model); }, 1);
  const double resolve_us =
      time_us([&] { hvss::deformation::resolve_onto_tool(frame, t.model); }, 200);
  std::printf(
      "kidney, 2 mm press: penalty_contact %.1f us (%d node forces); first resolution "
      "%.1f us (%d node + %d face moves, %d passes); resolve of a resolved state %.1f us\n",
      penalty_us, colliding, resolve_first_us, first.node_moves, first.face_moves, first.passes,
      resolve_us);
  // Reported, not asserted (tests never assert wall-clock times): the work was real.
  EXPECT_GT(colliding, 0);
  EXPECT_GT(first.node_moves + first.face_moves, 0);
}

}  // namespace
