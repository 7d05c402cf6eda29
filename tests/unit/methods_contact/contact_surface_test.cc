// Contact-surface deformation for the rigid sphere tool (Spillmann & Teschner 2005, rigid case):
// after the deformation step no node and no face penetrates the tool beyond the tolerance, also
// when the mesh is coarse and only a face or an edge cuts into the sphere; through the server
// step the end-of-step state is clear too, while the penalty method leaves penetration (the
// paper's Table I); no NaN over a press-and-withdraw path.

#include "server/deformation/contact_surface.h"
#include "server/loop/simulation.h"
#include "tests/unit/methods_contact/block_fixture.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>

namespace {

using hvss::contact_testing::block_scene;
using hvss::contact_testing::brute_penetration;
using hvss::contact_testing::frame_at;
using hvss::contact_testing::methods_scene;
using hvss::deformation::ContactSurfaceOptions;
using hvss::deformation::resolve_onto_tool;

constexpr double kRadius = 0.005;
constexpr double kTolerance = ContactSurfaceOptions{}.tolerance;  // 1e-5 m

// The hold's law (contact_surface.h): zero beyond the band, continuous with its slope at the
// band's edge and at the contact surface, its stiffness the derivative of its force (central
// differences), and a spring of k past the surface.
TEST(ContactSurface, HoldLawIsContinuousAndItsStiffnessIsItsSlope) {
  const double k = 1e5, w = 5e-5;
  using hvss::deformation::hold_law;
  EXPECT_EQ(hold_law(w, k, w).force, 0);
  EXPECT_EQ(hold_law(2 * w, k, w).stiffness, 0);
  for (double edge : {w, 0.0}) {
    const double e = 1e-12;
    EXPECT_NEAR(hold_law(edge - e, k, w).force, hold_law(edge + e, k, w).force, 1e-6);
    EXPECT_NEAR(hold_law(edge - e, k, w).stiffness, hold_law(edge + e, k, w).stiffness, 1e-2);
  }
  for (double g : {-2e-5, -1e-6, 1e-6, 2e-5, 4.9e-5}) {
    const double h = 1e-9;
    const double slope = -(hold_law(g + h, k, w).force - hold_law(g - h, k, w).force) / (2 * h);
    EXPECT_NEAR(hold_law(g, k, w).stiffness, slope, 1e-3 * k) << "gap " << g;
    EXPECT_GE(hold_law(g, k, w).force, 0);
  }
  EXPECT_NEAR(hold_law(-1e-5, k, w).force - hold_law(-2e-5, k, w).force, -k * 1e-5, 1e-9);
}

TEST(ContactSurface, PressedSphereLeavesNoPenetration) {
  auto t = block_scene(10, 10, 3, 0.002, kRadius);
  const Eigen::Vector3d c(0.0103, 0.0095, 0.006 + kRadius - 0.002);
  ASSERT_GT(brute_penetration(t, c).max(), 0.0019);
  const auto r = resolve_onto_tool(frame_at(t, c), t.model);
  EXPECT_GT(r.node_moves, 4);
  const auto left = brute_penetration(t, c);
  EXPECT_LE(left.node, kTolerance);
  EXPECT_LE(left.face, kTolerance);
  EXPECT_LE(r.max_node_depth, kTolerance);
  EXPECT_LE(r.max_face_depth, kTolerance);
  // Resolved points lie on the tool surface (plus the margin), not flung away from it.
  int on_surface = 0;
  for (const auto& x : t.model.positions()) {
    const double d = (x - c).norm();
    if (d < kRadius + 5e-4) {  // the faces between them must clear the sphere too
      EXPECT_GE(d, kRadius - kTolerance);
      ++on_surface;
    }
  }
  EXPECT_GT(on_surface, 4);
}

TEST(ContactSurface, CoarseFaceAndEdgeContactsAreResolved) {
  // 10 mm cubes: the 5 mm sphere, 1 mm deep, over a face interior and over an edge midpoint; no
  // vertex is inside in either case.
  for (const Eigen::Vector3d& at :
       {Eigen::Vector3d(0.0167, 0.0133, 0), Eigen::Vector3d(0.015, 0.015, 0),
        Eigen::Vector3d(0.015, 0.0205, 0)}) {
    auto t = block_scene(4, 4, 2, 0.01, kRadius);
    const Eigen::Vector3d c(at.x(), at.y(), 0.02 + kRadius - 0.001);
    const auto before = brute_penetration(t, c);
    ASSERT_LT(before.node, -1e-3) << at.transpose();  // no vertex inside
    ASSERT_NEAR(before.face, 0.001, 1e-12) << at.transpose();
    const auto r = resolve_onto_tool(frame_at(t, c), t.model);
    EXPECT_GT(r.face_moves, 0);
    EXPECT_EQ(r.node_moves, 0);
    const auto left = brute_penetration(t, c);
    EXPECT_LE(left.max(), kTolerance) << at.transpose();
    EXPECT_EQ(r.blocked_faces, 0);
  }
}

TEST(ContactSurface, PlacementRemovesOnlyTheVelocityIntoTheTool) {
  auto t = block_scene(10, 10, 3, 0.002, kRadius);
  const Eigen::Vector3d c(0.0103, 0.0095, 0.006 + kRadius - 0.001);
  const auto x0 =
      std::vector<Eigen::Vector3d>(t.model.positions().begin(), t.model.positions().end());
  resolve_onto_tool(frame_at(t, c), t.model);
  for (int i = 0; i < t.model.node_count(); ++i) {
    if (t.model.positions()[i] != x0[i]) {
      EXPECT_TRUE(t.model.velocities()[i].isZero());  // at rest before: at rest after
    }
  }
}

struct PathStats {
  double max_penetration_after = -1;  // end-of-step, brute force (m); < 0: clear
  double max_force = 0;
  bool finite = true;
  double mean_step_us = 0;
};

// Press 3 mm into the block's top, hold, slide 4 mm sideways, withdraw: 1.2 s at 500 Hz.
PathStats run_path(hvss::v1::DeformationMethod deformation, hvss::v1::ForceMethod force) {
  spdlog::set_level(spdlog::level::warn);
  auto tissue = block_scene(10, 10, 3, 0.002, kRadius);
  const Eigen::Vector3d above(0.0101, 0.0099, 0.006 + kRadius + 0.002);
  hvss::loop::Simulation sim(methods_scene(deformation, force), std::move(tissue));
  PathStats out;
  const int n = 600;
  double total_us = 0;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / n;
    Eigen::Vector3d c = above;
    if (s < 0.3) {
      c.z() -= 0.005 * s / 0.3;  // down 5 mm: 3 mm past first touch
    } else if (s < 0.7) {
      c.z() -= 0.005;
      c.x() += 0.004 * (s - 0.3) / 0.4;
    } else {
      c.z() -= 0.005 * (1 - (s - 0.7) / 0.3);
      c.x() += 0.004;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = sim.step(c);
    total_us +=
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    out.finite = out.finite && r.finite && r.force.allFinite();
    out.max_force = std::max(out.max_force, r.force.norm());
    out.max_penetration_after =
        std::max(out.max_penetration_after, brute_penetration(sim.tissue(), c).max());
  }
  out.mean_step_us = total_us / n;
  return out;
}

TEST(ContactSurface, ServerStepEndsWithoutPenetrationPenaltyDoesNot) {
  const auto contact = run_path(hvss::v1::DEFORMATION_CONTACT_SURFACE, hvss::v1::FORCE_PENALTY);
  const auto penalty = run_path(hvss::v1::DEFORMATION_PENALTY, hvss::v1::FORCE_PENALTY);
  std::printf(
      "block path: contact surface max penetration %.2e m, %.0f us/step; penalty %.2e m, "
      "peak force %.3f N, %.0f us/step\n",
      contact.max_penetration_after, contact.mean_step_us, penalty.max_penetration_after,
      penalty.max_force, penalty.mean_step_us);
  EXPECT_TRUE(contact.finite);
  EXPECT_TRUE(penalty.finite);
  EXPECT_LE(contact.max_penetration_after, kTolerance);
  EXPECT_GT(penalty.max_penetration_after, 1e-4);  // Table I: penalty -> penetration
  EXPECT_GT(penalty.max_force, 0);
}

}  // namespace
