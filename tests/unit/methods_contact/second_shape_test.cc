// The default pair on a shape hvss was not tuned on: SOFA's liver (liver2.msh in
// ${HVSS_SHARED_DIR}/meshes/sofa, 507 points / 1493 tetrahedra), scaled to the kidney's 110 mm,
// its lowest 15 % fixed, the kidney's material and tool: the scene hvss-bench scaling and peer
// build (bench/hvss_bench/scaling.h). The sphere follows press_tumour aimed at the liver's
// highest point and holds there 1 s. Over the hold's last 0.25 s the default pair's force (contact
// surface + the hold's reaction) on either tier is within 15 % of the FEM tier's support load,
// the tissue's reaction the continuum model gives.
#include "bench/hvss_bench/scaling.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

constexpr double kPressEnd = 2.3;  // s: press_tumour reaches the pressed point
constexpr double kHold = 1.0;      // s held there: the floppy liver settles
constexpr double kWindow = 0.25;   // s at the end of the hold averaged

struct Press {
  Eigen::Vector3d force{0, 0, 0}, support{0, 0, 0};  // means over the window, N
  double max_penetration = 0;
  int non_finite = 0;
};

Press press(const std::string& mesh, const std::string& model) {
  spdlog::set_level(spdlog::level::warn);
  const auto base =
      hvss::scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt");
  const auto scene = hvss::bench::scaling_scene(base, {"liver2", mesh, false, model});
  auto tissue = hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
  const auto path = hvss::loop::press_tumour(
      tissue.tool.start, hvss::loop::top_of(tissue, scene.objects(0).name()), tissue.tool.radius);
  hvss::loop::Simulation sim(scene, std::move(tissue));
  const auto& m = sim.tissue().model;
  std::vector<Eigen::Vector3d> internal(static_cast<std::size_t>(m.node_count()));
  const int steps = static_cast<int>(std::lround((kPressEnd + kHold) / sim.period()));
  const int window = static_cast<int>(std::lround(kWindow / sim.period()));
  Press out;
  for (int i = 1; i <= steps; ++i) {
    const auto r = sim.step(path.position(std::min(i * sim.period(), kPressEnd)));
    out.non_finite += r.finite ? 0 : 1;
    out.max_penetration = std::max(out.max_penetration, r.penetration);
    if (i > steps - window) {
      out.force += r.force / window;
      m.internal_forces(internal);
      for (int n = 0; n < m.node_count(); ++n) {
        if (m.is_fixed(n)) out.support -= internal[static_cast<std::size_t>(n)] / window;
      }
    }
  }
  std::printf(
      "liver2, %s: force (%.4f %.4f %.4f) N, support load (%.4f %.4f %.4f) N, "
      "penetration %.4f mm\n",
      model.c_str(), out.force.x(), out.force.y(), out.force.z(), out.support.x(), out.support.y(),
      out.support.z(), out.max_penetration * 1e3);
  return out;
}

TEST(SecondShape, DefaultPairReadsTheFemTiersReactionOnSofasLiver) {
  const auto mesh = std::filesystem::path(HVSS_SHARED_DIR) / "meshes" / "sofa" / "liver2.msh";
  if (!std::filesystem::exists(mesh)) {
    GTEST_SKIP() << mesh << " not found (SOFA's meshes are reference data; set HVSS_SHARED_DIR)";
  }
  const Press fem = press(mesh.string(), "fem");
  const Press mass_points = press(mesh.string(), "mass_point");
  ASSERT_EQ(fem.non_finite, 0);
  ASSERT_EQ(mass_points.non_finite, 0);
  const Eigen::Vector3d reaction = fem.support;
  ASSERT_GT(reaction.z(), 0.005) << "the 5 mm press must load the support";
  EXPECT_LE((fem.force - reaction).norm(), 0.15 * reaction.norm());
  EXPECT_LE((mass_points.force - reaction).norm(), 0.15 * reaction.norm());
  // Table I: the contact surface leaves no visible penetration on this shape either.
  EXPECT_LE(fem.max_penetration, 10e-6);
  EXPECT_LE(mass_points.max_penetration, 10e-6);
}

}  // namespace
