// The FEM tier's Hertz floor on a cheaper version of `hvss-bench hertz`: the same
// scene (scenes/hertz_block.pbtxt) run as the server runs it, on the coarser test mesh
// (scenes/meshes/hertz_block_test.msh, 21 269 tetrahedra instead of 32 892) and three depths (two
// under the sanitizers, tests/support/reduced_size.h) in
// the upper half of the range (d/R 0.05-0.1, where that mesh resolves the contact). Floor:
// within 10 % of Hertz at every depth, fitted exponent 1.5 +- 0.15 (measured on this version:
// ~+4.5..+7 %, ~1.46; the full range on the bench mesh in docs/RESULTS.md). It fails if the
// element, the calibration of E, the contact force or the quasi-static settling go wrong.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bench/hvss_bench/hertz.h"
#include "common/scene/scene_loader.h"
#include "tests/support/reduced_size.h"

namespace hvss::bench {
namespace {

TEST(HertzFloor, HertzFormulaAndFitAreRight) {
  // F = 4/3 E* sqrt(R) d^1.5, E* = E / (1 - nu^2): 4/3 * 12539.2 * 0.1 * 1e-4.5 at R = 10 mm,
  // d = 1 mm.
  EXPECT_NEAR(hertz_force(1e4, 0.45, 0.01, 1e-3), 0.0528698, 1e-6);
  std::vector<std::pair<double, double>> exact;
  for (double d : {1e-4, 3e-4, 1e-3}) exact.emplace_back(d, hertz_force(1e4, 0.45, 0.01, d));
  EXPECT_NEAR(fitted_exponent(exact), 1.5, 1e-12);
  EXPECT_NEAR(max_relative_error(exact, 1e4, 0.45, 0.01), 0, 1e-12);
  exact[1].second *= 1.08;
  EXPECT_NEAR(max_relative_error(exact, 1e4, 0.45, 0.01), 0.08, 1e-12);
  exact[0].second = 0;  // no logarithm: the fit says so
  EXPECT_TRUE(std::isnan(fitted_exponent(exact)));
}

TEST(HertzFloor, CorotationalFemMeetsHertzOnTheTestMesh) {
  v1::Scene scene = scene::load_scene(HVSS_SOURCE_DIR "/scenes/hertz_block.pbtxt");
  scene.mutable_objects(0)->set_mesh(HVSS_SOURCE_DIR "/scenes/meshes/hertz_block_test.msh");
  HertzOptions o;
  o.min_depth_ratio = 0.05;
  o.max_depth_ratio = 0.1;
  o.depths = hvss::test::reduced_size() ? 2 : 3;  // d/R 0.05 and 0.1 under the sanitizers
  const HertzResult result = run_hertz(scene, {v1::COROTATIONAL_FEM}, o);
  ASSERT_EQ(result.runs.size(), 1u);
  const HertzRun& fem = result.runs[0];
  std::printf("%s", format_table(result).c_str());
  EXPECT_TRUE(fem.settled);
  ASSERT_EQ(fem.samples.size(), static_cast<std::size_t>(o.depths));
  EXPECT_LT(fem.rel_error, 0.10);
  EXPECT_NEAR(fem.exponent, 1.5, 0.15);
}

}  // namespace
}  // namespace hvss::bench
