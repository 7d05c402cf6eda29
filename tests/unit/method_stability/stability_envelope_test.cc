// Points inside and outside each method's stability envelope (the envelopes are charted
// by `hvss-bench stability`, docs/RESULTS.md), and the running system's response when a step
// leaves it (server/loop/stability_guard.h): finite, bounded force, the tissue retried with finer
// sub-steps or restored.

#include "bench/hvss_bench/stability.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"
#include "tests/support/reduced_size.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cmath>

namespace {

using hvss::bench::method_case;
using hvss::bench::run_stability;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
constexpr double kPressAndStroke = 3.0;  // s of the path: approach, 5 mm press, sideways stroke

// The paper's scene: full size, or the 0.25x kidney under the sanitizers where the case holds at
// both sizes (tests/support/reduced_size.h; HVSS_TEST_REDUCED=1 checks it in Release).
hvss::v1::Scene full_scene() {
  spdlog::set_level(spdlog::level::err);
  return hvss::scene::load_scene(kScene);
}
hvss::v1::Scene scene() { return hvss::test::at_test_size(full_scene()); }

// Inside: the whole path (press, stroke, withdraw, settle) at the scene's settings; the contact
// surface with the deformable-model force only on a 4 x softer tissue (see below). One test per
// method, so CTest runs them in parallel.
class EveryMethod : public testing::TestWithParam<const char*> {};

TEST_P(EveryMethod, HasAStablePointOnTheWholePath) {
  const char* m = GetParam();
  auto c = method_case(m);
  if (c.method == "contact_surface") c.stiffness_scale = 0.25;
  const auto r = run_stability(scene(), c);
  EXPECT_TRUE(r.stable) << m << ": " << r.reason << " at t=" << r.fail_time_s;
  EXPECT_GT(r.peak_force_n, 0.02) << m << " never pressed";
}

INSTANTIATE_TEST_SUITE_P(StabilityEnvelope, EveryMethod,
                         testing::Values("penalty", "contact_surface", "insert_spring", "paper"),
                         [](const auto& info) { return std::string(info.param); });

// At the scene's tissue stiffness the contact surface with the deformable-model force is stable
// on the whole path, withdrawal included: the hold's law is continuous (contact_surface.h), so the
// held patch lets go gradually instead of in jumps.
TEST(StabilityEnvelope, ContactSurfaceWithDeformableModelLetsGoSmoothly) {
  const auto whole = run_stability(scene(), method_case("contact_surface"));
  EXPECT_TRUE(whole.stable) << whole.reason << " at t=" << whole.fail_time_s;
  EXPECT_GT(whole.peak_force_n, 0.02);
}

// The penalty spring 16 x stiffer (4800 N/m) chatters at the 250 Hz server step: the force jumps
// by more than a quarter of its peak from step to step (Table I's "bad stability" of penalty).
// Full size always: the 0.25x kidney's heavier surface nodes take that spring stably.
TEST(StabilityEnvelope, StiffPenaltyOscillates) {
  auto c = method_case("penalty");
  c.stiffness_scale = 16;
  const auto r = run_stability(full_scene(), c, false, kPressAndStroke);
  EXPECT_FALSE(r.stable);
  EXPECT_EQ(r.reason, "oscillation");
}

// Explicit Verlet far above the model's stable step fails at once.
TEST(StabilityEnvelope, VerletAboveItsStepLimitBlowsUp) {
  auto c = method_case("penalty");
  c.integrator = hvss::v1::VERLET;
  c.dt_s = 1e-4;
  const auto r = run_stability(scene(), c, false, 0.1);
  EXPECT_FALSE(r.stable);
  EXPECT_TRUE(r.reason == "non_finite" || r.reason == "blow_up") << r.reason;
  EXPECT_LT(r.explicit_step_limit_s, c.dt_s);  // the model's own estimate says so too
}

// The same failing case with the server's guard on (the running system): every step's force is
// finite and bounded, the tissue stays finite, and the guard says it acted.
TEST(StabilityEnvelope, GuardKeepsAFailingMethodSafe) {
  auto sc = scene();
  sc.set_integrator(hvss::v1::VERLET);
  sc.mutable_timing()->set_tissue_dt_s(1e-4);
  auto tissue = hvss::scene::build_tissue_scene(sc, hvss::scene::load_scene_meshes(sc));
  const auto path = hvss::loop::press_tumour_path(tissue);
  hvss::loop::Simulation sim(sc, std::move(tissue));
  ASSERT_TRUE(sim.stability_limits().enabled);  // on by default
  int restored = 0;
  while (sim.time() < 0.1) {
    const auto r = sim.step(path.position(sim.time() + sim.period()));
    ASSERT_TRUE(r.force.allFinite());
    ASSERT_LE(r.force.norm(), sim.stability_limits().max_tool_force + 1e-9);
    restored += r.health == hvss::loop::StepHealth::kRestored ? 1 : 0;
    ASSERT_TRUE(sim.tissue().model.finite()) << "t=" << r.time;
  }
  EXPECT_GT(restored, 0);
}

// Verlet at 2.5 x its stable step blows up within one server step; the guard's retry with 4 x
// finer sub-steps (0.6 x the limit) is stable, so the step is subdivided, not undone.
TEST(StabilityEnvelope, GuardSubdividesAStepJustOutsideTheEnvelope) {
  auto sc = scene();
  sc.set_integrator(hvss::v1::VERLET);
  sc.mutable_gravity()->set_z(-9.81);  // sets the tissue moving (at exact rest nothing would grow)
  const double period = 1.0 / sc.timing().server_rate_hz();
  double limit = 0;
  {
    const auto probe = hvss::scene::build_tissue_scene(sc, hvss::scene::load_scene_meshes(sc));
    limit = probe.model.explicit_step_limit_estimate();
  }
  ASSERT_GT(limit, 0);
  const auto n = static_cast<long>(std::ceil(period / (2.5 * limit)));
  sc.mutable_timing()->set_tissue_dt_s(period / static_cast<double>(n));
  hvss::loop::Simulation sim(
      sc, hvss::scene::build_tissue_scene(sc, hvss::scene::load_scene_meshes(sc)));
  const Eigen::Vector3d start = sim.tissue().tool.start;  // the tool stays in free space
  int subdivided = 0, restored = 0;
  for (int i = 0; i < 3 && subdivided == 0; ++i) {
    const auto r = sim.step(start);
    subdivided += r.health == hvss::loop::StepHealth::kSubdivided ? 1 : 0;
    restored += r.health == hvss::loop::StepHealth::kRestored ? 1 : 0;
  }
  EXPECT_GT(subdivided, 0);
  EXPECT_EQ(restored, 0);
  EXPECT_TRUE(sim.tissue().model.finite());
}

}  // namespace
