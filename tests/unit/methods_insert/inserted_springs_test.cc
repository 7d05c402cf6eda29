// The spring set of the insert-spring approach on hand-made contacts: insertion at the contact
// point or at the first-contact point, force = -k * stretch exactly, action = reaction, dedupe,
// cap, and the three removal rules (inserted_springs.h).

#include "server/deformation/inserted_springs.h"

#include <gtest/gtest.h>

#include <vector>

namespace {

using Eigen::Vector3d;
using hvss::collision::Contact;
using hvss::deformation::ContactFrame;
using hvss::deformation::InsertedSprings;
using hvss::deformation::InsertSpringSettings;

constexpr double kRadius = 0.004;
constexpr double kStiffness = 25;

// Two outward (+z) triangles in the plane z = 0, 10 mm squares.
struct Plane {
  hvss::scene::SurfaceTable surfaces{{"plane", 0, {{0, 1, 2}, {1, 3, 2}}}};
  std::vector<Vector3d> positions{{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0.01, 0.01, 0}};
};

// The contact a sphere at `centre` (above triangle 0, centre outside) has with triangle 0.
Contact contact_below(const Vector3d& centre, int triangle = 0) {
  const Vector3d p(centre.x(), centre.y(), 0);
  // Barycentric of p in triangle 0 = (0, 1, 2): p = a + u (b - a) + v (c - a).
  const double u = p.x() / 0.01, v = p.y() / 0.01;
  return {0, triangle, {1 - u - v, u, v}, p, {0, 0, 1}, kRadius - centre.z()};
}

InsertSpringSettings settings(int max_springs = 64, double release = 0.001) {
  return {kStiffness, release, max_springs, 0.02};
}

TEST(InsertedSprings, NoContactNoSpring) {
  Plane w;
  InsertedSprings springs(settings());
  ContactFrame frame{{0.002, 0.003, 0.01}, kRadius, std::nullopt, {}, &w.surfaces};
  const auto u = springs.update(frame, w.positions);
  EXPECT_EQ(u.inserted, 0);
  EXPECT_TRUE(springs.springs().empty());
  EXPECT_TRUE(springs.tool_force(frame.tool_centre, w.positions).isZero());
}

TEST(InsertedSprings, ForceIsMinusStiffnessTimesStretch) {
  Plane w;
  InsertedSprings springs(settings());
  const Vector3d centre(0.002, 0.003, kRadius - 0.0005);  // 0.5 mm deep
  ContactFrame frame{centre, kRadius, std::nullopt, {contact_below(centre)}, &w.surfaces};
  ASSERT_EQ(springs.update(frame, w.positions).inserted, 1);
  const auto& s = springs.springs()[0];
  EXPECT_EQ(s.nodes, (std::array<int, 3>{0, 1, 2}));
  // Tissue end at the contact point, tool end on the sphere facing the tissue.
  EXPECT_TRUE(springs.tissue_point(s, w.positions).isApprox(Vector3d(0.002, 0.003, 0)));
  EXPECT_TRUE(s.tool_offset.isApprox(Vector3d(0, 0, -kRadius)));
  // Stretch = -depth * n, force on the tool = +k depth n (out of the tissue).
  const Vector3d stretch = springs.stretch(s, centre, w.positions);
  EXPECT_NEAR((stretch - Vector3d(0, 0, -0.0005)).norm(), 0, 1e-15);
  EXPECT_NEAR(
      (springs.tool_force(centre, w.positions) - Vector3d(0, 0, kStiffness * 0.0005)).norm(), 0,
      1e-12);
  // The tool moves, the tissue does not: the tool end follows rigidly, F = -k (s0 + delta).
  const Vector3d delta(0.0003, -0.0002, -0.0004);
  EXPECT_NEAR(
      (springs.tool_force(centre + delta, w.positions) + kStiffness * (stretch + delta)).norm(), 0,
      1e-12);
  // The tissue node moves: the tissue end follows by its barycentric weight.
  auto moved = w.positions;
  moved[1] += Vector3d(0, 0, -0.001);
  const Vector3d expected = -kStiffness * (stretch - s.barycentric[1] * Vector3d(0, 0, -0.001));
  EXPECT_NEAR((springs.tool_force(centre, moved) - expected).norm(), 0, 1e-12);
}

TEST(InsertedSprings, ActionEqualsReaction) {
  Plane w;
  InsertedSprings springs(settings(64, 0.01));
  const Vector3d centre(0.004, 0.004, kRadius - 0.001);
  Contact a = contact_below(centre);
  // On triangle 1 at (5.5, 5, 0) mm, inside the tool.
  Contact b{0, 1, {0.5, 0.05, 0.45}, {0.0055, 0.005, 0}, Vector3d(0.1, 0, 1).normalized(), 0.0002};
  ContactFrame frame{centre, kRadius, std::nullopt, {a, b}, &w.surfaces};
  springs.update(frame, w.positions);
  ASSERT_EQ(springs.springs().size(), 2u);
  const Vector3d tool = springs.tool_force(centre + Vector3d(0.0001, 0, -0.0002), w.positions);
  Vector3d sum = Vector3d::Zero();
  for (const auto& [node, f] :
       springs.node_forces(centre + Vector3d(0.0001, 0, -0.0002), w.positions)) {
    EXPECT_GE(node, 0);
    EXPECT_LE(node, 3);
    sum += f;
  }
  EXPECT_LT((sum + tool).norm(), 1e-14);
  EXPECT_GT(tool.z(), 0);
}

TEST(InsertedSprings, FirstContactAnchorsWhereTheToolFirstTouched) {
  Plane w;
  InsertedSprings springs(settings());
  // First touch at (2, 3) mm; the tool then moved 0.6 mm down and 0.3 mm along x in one step.
  const Vector3d first(0.002, 0.003, kRadius);
  const Vector3d centre = first + Vector3d(0.0003, 0, -0.0006);
  ContactFrame frame{centre, kRadius, first, {contact_below(centre)}, &w.surfaces};
  ASSERT_EQ(springs.update(frame, w.positions).inserted, 1);
  const auto& s = springs.springs()[0];
  EXPECT_NEAR((springs.tissue_point(s, w.positions) - Vector3d(0.002, 0.003, 0)).norm(), 0, 1e-15);
  // Stretch = the tool's motion since first contact.
  EXPECT_NEAR((springs.stretch(s, centre, w.positions) - (centre - first)).norm(), 0, 1e-15);
}

TEST(InsertedSprings, OneSpringPerTriangleAndCapped) {
  Plane w;
  const Vector3d centre(0.004, 0.004, kRadius - 0.0005);
  Contact again = contact_below(centre);
  again.barycentric = {0.3, 0.3, 0.4};
  // On triangle 1 at (5.2, 5, 0) mm, inside the tool.
  Contact other{0, 1, {0.5, 0.02, 0.48}, {0.0052, 0.005, 0}, {0, 0, 1}, 0.0002};
  ContactFrame frame{
      centre, kRadius, std::nullopt, {contact_below(centre), again, other}, &w.surfaces};
  InsertedSprings springs(settings(64, 0.01));
  EXPECT_EQ(springs.update(frame, w.positions).inserted, 2);
  EXPECT_EQ(springs.update(frame, w.positions).inserted, 0);  // already held
  EXPECT_EQ(springs.springs().size(), 2u);
  InsertedSprings capped(settings(1));
  EXPECT_EQ(capped.update(frame, w.positions).inserted, 1);
  EXPECT_EQ(capped.springs()[0].triangle, 0);  // nearest contact first
}

TEST(InsertedSprings, ReleasedWhenTheToolPullsAwayAndNoLongerTouches) {
  Plane w;
  InsertedSprings springs(settings());
  const Vector3d centre(0.002, 0.003, kRadius - 0.0005);
  ContactFrame pressed{centre, kRadius, std::nullopt, {contact_below(centre)}, &w.surfaces};
  springs.update(pressed, w.positions);
  // Still compressive (tool end below the tissue point) without a contact: kept.
  ContactFrame lifted{centre + Vector3d(0, 0, 0.0004), kRadius, std::nullopt, {}, &w.surfaces};
  EXPECT_EQ(springs.update(lifted, w.positions).removed, 0);
  // Tool end above the tissue point and no contact: released.
  ContactFrame away{centre + Vector3d(0, 0, 0.0006), kRadius, std::nullopt, {}, &w.surfaces};
  EXPECT_EQ(springs.update(away, w.positions).removed, 1);
  EXPECT_TRUE(springs.springs().empty());
}

TEST(InsertedSprings, PulledOffBeyondTheReleaseDistanceEvenInContact) {
  Plane w;
  InsertedSprings springs(settings());
  const Vector3d centre(0.002, 0.003, kRadius - 0.0005);
  ContactFrame pressed{centre, kRadius, std::nullopt, {contact_below(centre)}, &w.surfaces};
  springs.update(pressed, w.positions);
  // The tissue point was dragged 1.6 mm into the tool (tool end 1.1 mm above it) and the
  // triangle still reports a contact: pulled off, and not re-inserted there (the new spring
  // would be pulled off as well).
  auto sunk = w.positions;
  for (auto& p : sunk) p.z() -= 0.0016;
  ContactFrame still{centre, kRadius, std::nullopt, {contact_below(centre)}, &w.surfaces};
  const auto u = springs.update(still, sunk);
  EXPECT_EQ(u.removed, 1);
  EXPECT_EQ(u.inserted, 0);
}

TEST(InsertedSprings, SlipsWhenDraggedAlongTheSurfaceKeepingItsNormalForce) {
  Plane w;
  InsertedSprings springs(settings());
  const double depth = 0.0005;
  const Vector3d centre(0.002, 0.003, kRadius - depth);
  ContactFrame pressed{centre, kRadius, std::nullopt, {contact_below(centre)}, &w.surfaces};
  springs.update(pressed, w.positions);
  const double normal = kStiffness * depth;
  // Coulomb cap of the tangential stretch (header: min(release distance, friction x depth)).
  const double cap = std::min(settings().release_distance, settings().friction * depth);
  // Slid by less than the cap: sticks, a tangential force k x slide resists the slide.
  const Vector3d a_bit = centre + Vector3d(0.5 * cap, 0, 0);
  ContactFrame a{a_bit, kRadius, std::nullopt, {contact_below(a_bit)}, &w.surfaces};
  auto u = springs.update(a, w.positions);
  EXPECT_EQ(u.removed, 0);
  EXPECT_EQ(u.slipped, 0);
  EXPECT_NEAR(springs.tool_force(a_bit, w.positions).x(), -kStiffness * 0.5 * cap, 1e-12);
  // Slid 1.2 mm, beyond the release distance: the spring stays and slips (no removal). Its tissue
  // end X (the plane does not move here) is now off the tool's axis: the force is the radial push k
  // (R - |X - c|) out of the tool plus a tangential drag of at most k x the cap at the new depth
  // (up to the re-projection onto the sphere).
  const Vector3d further = centre + Vector3d(0.0012, 0, 0);
  ContactFrame b{further, kRadius, std::nullopt, {contact_below(further)}, &w.surfaces};
  u = springs.update(b, w.positions);
  EXPECT_EQ(u.removed, 0);
  EXPECT_EQ(u.slipped, 1);
  EXPECT_EQ(u.inserted, 0);  // the triangle holds its spring
  const auto& spring = springs.springs()[0];
  const Vector3d x = springs.tissue_point(spring, w.positions);
  const double now = kRadius - (x - further).norm();
  ASSERT_GT(now, 0);
  const Vector3d radial = kStiffness * now * (further - x).normalized();
  const Vector3d f = springs.tool_force(further, w.positions);
  const double cap_now = std::min(settings().release_distance, settings().friction * now);
  EXPECT_LE((f - radial).norm(), kStiffness * cap_now * (1 + cap_now / kRadius));
  EXPECT_GT(f.z(), 0);  // still pushes the tool out of the tissue
  EXPECT_GT(normal, 0);
}

TEST(InsertedSprings, BalanceAnchorStaysAtTheTouchedPointsRestPosition) {
  Plane w;
  auto fixed = settings();
  fixed.anchor = hvss::deformation::SpringAnchor::balance;
  InsertedSprings springs(fixed);
  const Vector3d first(0.002, 0.003, kRadius);
  const Vector3d centre = first + Vector3d(0, 0, -0.0005);
  ContactFrame frame{centre, kRadius, first, {contact_below(centre)}, &w.surfaces};
  springs.update(frame, w.positions, w.positions);
  // A placement deformation carries the tissue along with the tool: the spring still measures
  // the tool's travel since first contact, F = -k (c - c0).
  auto carried = w.positions;
  for (auto& p : carried) p.z() -= 0.0005;
  const Vector3d deeper = centre + Vector3d(0, 0, -0.0005);
  ContactFrame next{deeper, kRadius, std::nullopt, {contact_below(deeper)}, &w.surfaces};
  EXPECT_EQ(springs.update(next, carried, w.positions).removed, 0);
  EXPECT_NEAR((springs.tool_force(deeper, carried) + kStiffness * (deeper - first)).norm(), 0,
              1e-12);
  // Back above the first-contact point: released.
  ContactFrame back{first + Vector3d(0, 0, 0.0001), kRadius, std::nullopt, {}, &w.surfaces};
  EXPECT_EQ(springs.update(back, carried, w.positions).removed, 1);
}

TEST(InsertedSprings, BalanceAnchorStartsRadialAndSkipsRestPointsOutsideTheTool) {
  Plane w;
  auto fixed = settings();
  fixed.anchor = hvss::deformation::SpringAnchor::balance;
  InsertedSprings springs(fixed);
  const Vector3d centre(0.004, 0.003, kRadius - 0.0005);
  ContactFrame frame{centre, kRadius, std::nullopt, {contact_below(centre)}, &w.surfaces};
  // The tissue under the tool was dragged 4 mm along x by its neighbours: its rest position
  // (0, 3, 0) mm is outside the tool, which does not hold it: no spring.
  auto rest = w.positions;
  for (auto& p : rest) p.x() -= 0.004;
  EXPECT_EQ(springs.update(frame, w.positions, rest).inserted, 0);
  // Dragged 1.5 mm (more than the release distance, yet a spring is inserted): its rest point
  // X is inside the tool; the spring starts radial, F = -k (R - |X - c|) (X - c)/|X - c|, with no
  // tangential stretch however far the placement moved the material point.
  for (auto& p : rest) p.x() += 0.0025;
  EXPECT_EQ(springs.update(frame, w.positions, rest).inserted, 1);
  const Vector3d x = springs.springs()[0].balance;
  const Vector3d u = (x - centre).normalized();
  EXPECT_NEAR(
      (springs.tool_force(centre, w.positions) + kStiffness * (kRadius - (x - centre).norm()) * u)
          .norm(),
      0, 1e-12);
}

TEST(InsertedSprings, BalanceAnchorNeedsTheRestPositions) {
  Plane w;
  auto fixed = settings();
  fixed.anchor = hvss::deformation::SpringAnchor::balance;
  InsertedSprings springs(fixed);
  ContactFrame frame{{0.002, 0.003, 0.0035}, kRadius, std::nullopt, {}, &w.surfaces};
  EXPECT_THROW(springs.update(frame, w.positions), std::invalid_argument);
}

}  // namespace
