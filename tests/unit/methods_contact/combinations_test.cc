// Every deformation x force combination (3 x 3) on the paper's scene and the built-in
// press_tumour path (approach, press 5 mm into the tumour top, stroke 6 mm sideways, withdraw):
//   - no NaN, no blow-up: every step finite and the force within the PHANToM Desktop's range
//     (7.9 N, the paper's device); no force once the tool is withdrawn;
//   - the paper's Table I, measured: contact surface leaves no penetration beyond its tolerance
//     (ContactSurfaceOptions::tolerance, 10 um), insert spring none beyond its release distance
//     (1 mm: the springs are zero-length, so the tissue lags the tool by their stretch), penalty
//     some (more than the contact surface's tolerance);
//   - action = reaction between tool and tissue, where the force method measures the same
//     interaction the deformation applies (the deformable-model and insert-spring forces with
//     every deformation, the penalty force with its own): at the end of the press, where
//     the tool comes to rest slowly, the force on the tool equals the load the tissue passes to
//     its support (the internal forces at the fixed hilum nodes; the internal forces of the
//     tissue sum to zero, so at rest sum_free f_int = -sum_fixed f_int = the tool's push);
//   - for the paper's pair (contact surface + insert spring), the normal force stays during the
//     stroke (it must not collapse to 0 as the tool slides).
#include "server/deformation/contact_surface.h"
#include "server/deformation/insert_spring_deformation.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/scene_loader.h"
#include "server/scene/scene_meshes.h"
#include "tests/support/reduced_size.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

namespace {

using hvss::v1::DeformationMethod;
using hvss::v1::ForceMethod;

constexpr double kDeviceMaxForce = 7.9;  // N, PHANToM Desktop (paper, Sec. III)
constexpr double kPressEnd = 2.3;        // s: press_tumour reaches the pressed point (at rest)
constexpr double kStrokeEnd = 3.5;       // s: end of the sideways stroke
constexpr double kWithdrawn = 4.6;       // s: the tool is back at its start height

struct PathRun {
  double max_force = 0, max_penetration = 0;
  Eigen::Vector3d force_at_press{0, 0, 0}, support_at_press{0, 0, 0};
  double min_stroke_normal = 1e9, max_step_change = 0, max_withdrawn_force = 0;
  int non_finite = 0, tunnelled = 0;
  double penalty_stiffness = 0;  // N/m, the scene's
};

PathRun run_path(DeformationMethod d, ForceMethod f) {
  spdlog::set_level(spdlog::level::warn);
  // The 0.25x kidney under the sanitizers (tests/support/reduced_size.h); the bounds below hold
  // at both sizes (HVSS_TEST_REDUCED=1 checks it in Release).
  auto scene = hvss::test::at_test_size(
      hvss::scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt"));
  scene.mutable_methods()->set_deformation(d);
  scene.mutable_methods()->set_force(f);
  auto tissue = hvss::scene::build_tissue_scene(scene, hvss::scene::load_scene_meshes(scene));
  const auto path = hvss::loop::press_tumour_path(tissue);
  hvss::loop::Simulation sim(scene, std::move(tissue));
  const int steps = static_cast<int>(std::lround(path.duration() / sim.period()));
  const int press_step = static_cast<int>(std::lround(kPressEnd / sim.period()));
  std::vector<Eigen::Vector3d> internal(sim.tissue().model.node_count());
  PathRun out;
  out.penalty_stiffness = scene.methods().penalty_stiffness_n_per_m();
  Eigen::Vector3d previous(0, 0, 0);
  for (int i = 1; i <= steps; ++i) {
    const double t = i * sim.period();
    const auto r = sim.step(path.position(t));
    out.non_finite += r.finite ? 0 : 1;
    out.tunnelled += r.tunnelled ? 1 : 0;
    out.max_force = std::max(out.max_force, r.force.norm());
    out.max_penetration = std::max(out.max_penetration, r.penetration);
    if (t > kPressEnd && t <= kStrokeEnd) {
      out.min_stroke_normal = std::min(out.min_stroke_normal, r.force.z());
      out.max_step_change = std::max(out.max_step_change, (r.force - previous).norm());
    }
    if (t >= kWithdrawn)
      out.max_withdrawn_force = std::max(out.max_withdrawn_force, r.force.norm());
    if (i == press_step) {
      out.force_at_press = r.force;
      const auto& m = sim.tissue().model;
      m.internal_forces(internal);
      for (int n = 0; n < m.node_count(); ++n) {
        if (m.is_fixed(n)) out.support_at_press -= internal[n];
      }
    }
    previous = r.force;
  }
  std::printf(
      "%s + %s: peak %.3f N, penetration %.4f mm, at press F = (%.3f %.3f %.3f) N, support "
      "load (%.3f %.3f %.3f) N, stroke min Fz %.3f N, max step change %.3f N\n",
      std::string(sim.deformation_name()).c_str(), std::string(sim.force_name()).c_str(),
      out.max_force, out.max_penetration * 1e3, out.force_at_press.x(), out.force_at_press.y(),
      out.force_at_press.z(), out.support_at_press.x(), out.support_at_press.y(),
      out.support_at_press.z(), out.min_stroke_normal, out.max_step_change);
  return out;
}

class Combination : public testing::TestWithParam<std::tuple<DeformationMethod, ForceMethod>> {};

TEST_P(Combination, PressTumourPath) {
  const auto [d, f] = GetParam();
  const PathRun r = run_path(d, f);
  EXPECT_EQ(r.non_finite, 0);
  EXPECT_EQ(r.tunnelled, 0);
  EXPECT_LE(r.max_force, kDeviceMaxForce);
  // Table I: the penalty force after the contact surface reads at most its stiffness times the
  // surface's tolerance (no penetration is left to measure: why the paper pairs the contact
  // surface with insert springs); every other pair feels the 5 mm press.
  const double cs_tolerance = hvss::deformation::ContactSurfaceOptions{}.tolerance;
  if (d == hvss::v1::DEFORMATION_CONTACT_SURFACE && f == hvss::v1::FORCE_PENALTY) {
    EXPECT_LE(r.max_force, r.penalty_stiffness * cs_tolerance);
  } else {
    EXPECT_GT(r.max_force, 0) << "the tool presses 5 mm into the tumour: some force must appear";
  }
  EXPECT_EQ(r.max_withdrawn_force, 0);

  // Table I.
  const double release = hvss::deformation::InsertSpringSettings{}.release_distance;
  if (d == hvss::v1::DEFORMATION_CONTACT_SURFACE) {
    EXPECT_LE(r.max_penetration, cs_tolerance);
  }
  if (d == hvss::v1::DEFORMATION_INSERT_SPRING) {
    EXPECT_LE(r.max_penetration, release);
  }
  if (d == hvss::v1::DEFORMATION_PENALTY) {
    EXPECT_GT(r.max_penetration, cs_tolerance);
  }

  // Action = reaction at rest, where force and deformation measure the same interaction: the
  // deformable model reads the tissue's internal forces over the contact patch and the
  // insert-spring force the springs the deformation holds the tissue with (its hold, springs or
  // penalty loads, contact_spring_force.h), whatever the deformation. Not checked: the penalty
  // force with the contact surface (it reads ~0: no penetration is left) and with the insert
  // springs (it measures penetration with its own stiffness, a different law than applied).
  const bool consistent = f == hvss::v1::FORCE_DEFORMABLE_MODEL ||
                          f == hvss::v1::FORCE_INSERT_SPRING ||
                          (d == hvss::v1::DEFORMATION_PENALTY && f == hvss::v1::FORCE_PENALTY);
  if (consistent) {
    ASSERT_GT(r.support_at_press.norm(), 0);
    EXPECT_LE((r.force_at_press - r.support_at_press).norm(), 0.1 * r.support_at_press.norm());
  }

  // Contact surface + deformable model: the force stays in the range the other methods measure
  // on this path (0.05-1 N), with no spike during the stroke (a flickering contact set spikes to
  // several N).
  if (d == hvss::v1::DEFORMATION_CONTACT_SURFACE && f == hvss::v1::FORCE_DEFORMABLE_MODEL) {
    EXPECT_GE(r.force_at_press.norm(), 0.05);
    EXPECT_LE(r.max_force, 1.0);
  }

  // The paper's pair keeps its normal force while the tool strokes sideways pressed 5 mm in.
  // Geometry bound: moving 6 mm across the 9 mm tumour at constant height lowers the depth into
  // the undeformed tumour from 5 to 9 + 5 - sqrt(6^2 + 9^2) = 3.2 mm (x0.64), so a quarter of the
  // resting force is a loose floor. No jolt: no step changes the force by more than a third of it
  // (the hold's law is continuous, contact_surface.h).
  if (d == hvss::v1::DEFORMATION_CONTACT_SURFACE && f == hvss::v1::FORCE_INSERT_SPRING) {
    EXPECT_GT(r.force_at_press.z(), 0);
    EXPECT_GE(r.min_stroke_normal, 0.25 * r.force_at_press.z());
    EXPECT_LE(r.max_step_change, 0.34 * r.force_at_press.norm());
  }
}

// The paper's insert spring taken literally (springs to the rest positions, Table III as
// printed): bounded and finite on the paper's pair, and larger than the tissue's reaction (it
// measures how far the tool holds the tissue from rest; docs/ARCHITECTURE.md).
TEST(BalanceSprings, ReadMoreThanTheSupportLoadOnThePapersPair) {
  const PathRun r =
      run_path(hvss::v1::DEFORMATION_CONTACT_SURFACE, hvss::v1::FORCE_INSERT_SPRING_BALANCE);
  EXPECT_EQ(r.non_finite, 0);
  EXPECT_LE(r.max_force, kDeviceMaxForce);
  EXPECT_EQ(r.max_withdrawn_force, 0);
  EXPECT_GT(r.force_at_press.norm(), 1.5 * r.support_at_press.norm());
}

std::string name(const testing::TestParamInfo<Combination::ParamType>& info) {
  const auto [d, f] = info.param;
  const char* dn = d == hvss::v1::DEFORMATION_PENALTY           ? "Penalty"
                   : d == hvss::v1::DEFORMATION_CONTACT_SURFACE ? "ContactSurface"
                                                                : "InsertSpring";
  const char* fn = f == hvss::v1::FORCE_PENALTY            ? "PenaltyForce"
                   : f == hvss::v1::FORCE_DEFORMABLE_MODEL ? "DeformableModelForce"
                                                           : "InsertSpringForce";
  return std::string(dn) + "_" + fn;
}

INSTANTIATE_TEST_SUITE_P(AllNine, Combination,
                         testing::Combine(testing::Values(hvss::v1::DEFORMATION_PENALTY,
                                                          hvss::v1::DEFORMATION_CONTACT_SURFACE,
                                                          hvss::v1::DEFORMATION_INSERT_SPRING),
                                          testing::Values(hvss::v1::FORCE_PENALTY,
                                                          hvss::v1::FORCE_DEFORMABLE_MODEL,
                                                          hvss::v1::FORCE_INSERT_SPRING)),
                         name);

}  // namespace
