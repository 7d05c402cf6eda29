// Heidelberger et al. 2004's consistent penetration depth for the sphere tool and the penalty
// contact built on it: depth against the analytic sphere depth, continuity of the force across
// mesh edges, action = reaction, and the coarse-mesh face contact.

#include "server/deformation/sphere_penetration.h"
#include "server/deformation/penalty_contact.h"
#include "tests/unit/methods_contact/block_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

using hvss::contact_testing::block_scene;
using hvss::contact_testing::frame_at;
using hvss::deformation::penalty_contact;
using hvss::deformation::sphere_penetration;

constexpr double kRadius = 0.005;
constexpr double kStiffness = 300;

// Sphere pressed `depth` into the flat top of a block of edge h: depth of every inside node vs
// the exact r - |x - c|, direction vs the radial direction.
struct DepthError {
  int nodes = 0;
  double depth = 0;       // max |d - (r - |x - c|)| (m)
  double angle = 0;       // max angle to (x - c)/|x - c| (rad)
  double deepest = 0;     // max exact depth (m)
  double paper_over = 0;  // max (paper's propagated depth - exact) / pressed depth
};
DepthError depth_error(int n, double h, double depth) {
  const auto t = block_scene(n, n, 3, h, kRadius);
  const double top = 3 * h;
  // Off the mesh symmetry, so the inside set is generic.
  const Eigen::Vector3d c(n * h / 2 + 0.31 * h, n * h / 2 - 0.17 * h, top + kRadius - depth);
  const auto pen = sphere_penetration(frame_at(t, c), t.model.positions());
  DepthError e;
  const double e_deepest_hint = depth;
  for (const auto& p : pen.nodes) {
    const Eigen::Vector3d x = t.model.positions()[p.node];
    const double exact = kRadius - (x - c).norm();
    const Eigen::Vector3d radial = (x - c).normalized();
    e.depth = std::max(e.depth, std::abs(p.depth - exact));
    e.paper_over = std::max(e.paper_over, (p.heidelberger_depth - exact) / e_deepest_hint);
    EXPECT_GE(p.heidelberger_depth, exact - 1e-12);  // planar extrapolation: overestimates
    e.angle = std::max(e.angle, std::acos(std::clamp(p.direction.dot(radial), -1.0, 1.0)));
    e.deepest = std::max(e.deepest, exact);
    ++e.nodes;
  }
  EXPECT_EQ(pen.unreached, 0);
  std::printf(
      "h %.0f mm: %d nodes inside, depth error %.3f mm (deepest %.3f mm), angle %.3f rad; "
      "paper's propagated depth over by up to %.0f%% of the press\n",
      h * 1e3, e.nodes, e.depth * 1e3, e.deepest * 1e3, e.angle, 100 * e.paper_over);
  return e;
}

TEST(SpherePenetration, DepthMatchesTheSphereOnAFlatFace) {
  // 1.5 mm into a 1 mm and a 2 mm mesh: 40 and 10 nodes inside, border and propagated.
  for (const auto& [n, h] : {std::pair{20, 0.001}, std::pair{10, 0.002}}) {
    const auto e = depth_error(n, h, 0.0015);
    EXPECT_GT(e.nodes, 5);
    EXPECT_LT(e.depth, 0.02 * e.deepest) << h;  // measured ~1 um of 1.5 mm
    EXPECT_LT(e.angle, 0.1) << h;               // measured 0.04-0.05 rad
    // The paper's own propagated depth extrapolates the sphere as planes: it overestimates.
    EXPECT_GT(e.paper_over, 0.3) << h;
  }
}

TEST(SpherePenetration, BorderAndPropagatedPointsPushOutOfTheTool) {
  const auto t = block_scene(20, 20, 3, 0.001, kRadius);
  const Eigen::Vector3d c(0.0103, 0.0098, 0.003 + kRadius - 0.002);
  const auto pen = sphere_penetration(frame_at(t, c), t.model.positions());
  int border = 0, propagated = 0;
  for (const auto& p : pen.nodes) {
    (p.border ? border : propagated) += 1;
    EXPECT_GT(p.depth, 0);
    EXPECT_NEAR(p.direction.norm(), 1, 1e-12);
    EXPECT_GT(p.direction.dot(t.model.positions()[p.node] - c), 0);  // away from the centre
    EXPECT_LT(p.direction.z(), 0);                                   // into the block
  }
  EXPECT_GT(border, 0);
  EXPECT_GT(propagated, 0);
}

TEST(PenaltyContact, ActionEqualsReaction) {
  const auto t = block_scene(10, 10, 3, 0.002, kRadius);
  for (double depth : {0.0005, 0.001, 0.002, 0.003}) {
    const Eigen::Vector3d c(0.0093, 0.0111, 0.006 + kRadius - depth);
    const auto p = penalty_contact(frame_at(t, c), t.model.positions(), kStiffness);
    ASSERT_GT(p.tool_force.norm(), 0);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& [node, f] : p.node_forces) sum += f;
    EXPECT_LT((sum + p.tool_force).norm(), 1e-14 * p.tool_force.norm() + 1e-300) << depth;
    EXPECT_GT(p.tool_force.z(), 0) << depth;  // the tissue pushes the tool back up
  }
}

TEST(PenaltyContact, CoarseFaceBetweenVerticesGivesForce) {
  // 10 mm cubes, 5 mm sphere 0.5 mm into the top face over a triangle's centroid: its footprint
  // (2.2 mm) reaches no vertex and no other triangle.
  const auto t = block_scene(4, 4, 2, 0.01, kRadius);
  const double top = 0.02;
  // Find the top triangle under (x, y) = (13.3, 13.3) mm and use its centroid.
  Eigen::Vector3d centroid = Eigen::Vector3d::Constant(-1);
  for (const auto& tri : t.surfaces[0].triangles) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    bool on_top = true;
    for (auto v : tri) {
      g += t.model.positions()[v] / 3;
      on_top = on_top && std::abs(t.model.positions()[v].z() - top) < 1e-12;
    }
    if (on_top && g.x() > 0.01 && g.x() < 0.02 && g.y() > 0.01 && g.y() < 0.02) {
      centroid = g;
      break;
    }
  }
  ASSERT_GT(centroid.x(), 0);
  const double depth = 0.0005;
  const Eigen::Vector3d c(centroid.x(), centroid.y(), top + kRadius - depth);
  const auto frame = frame_at(t, c);
  const auto pen = sphere_penetration(frame, t.model.positions());
  EXPECT_TRUE(pen.nodes.empty());
  ASSERT_EQ(pen.faces.size(), 1u);
  EXPECT_NEAR(pen.faces[0].depth, depth, 1e-12);
  const auto p = penalty_contact(frame, t.model.positions(), kStiffness);
  EXPECT_TRUE(p.tool_force.isApprox(Eigen::Vector3d(0, 0, kStiffness * depth), 1e-9));
  EXPECT_EQ(p.node_forces.size(), 3u);
}

// Dense sideways sweep of a pressed sphere across the edges and vertices of a coarse mesh: the
// force changes continuously — no step of 10 um changes it by more than a bound, and its
// direction never turns by more than a few degrees in one step.
TEST(PenaltyContact, ForceIsContinuousAcrossEdges) {
  const auto t = block_scene(6, 6, 2, 0.004, kRadius);
  const double top = 0.008;
  for (double depth : {0.0007, 0.0015}) {
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    double peak = 0, largest_jump = 0, largest_turn = 0;
    const double step = 1e-5;
    for (double s = 0.006; s <= 0.018; s += step) {
      const Eigen::Vector3d c(s, 0.3 * s + 0.0041, top + kRadius - depth);
      const auto f = penalty_contact(frame_at(t, c), t.model.positions(), kStiffness).tool_force;
      ASSERT_TRUE(f.allFinite());
      peak = std::max(peak, f.norm());
      if (previous.norm() > 0) {
        largest_jump = std::max(largest_jump, (f - previous).norm());
        largest_turn =
            std::max(largest_turn,
                     std::acos(std::clamp(f.normalized().dot(previous.normalized()), -1.0, 1.0)));
      }
      previous = f;
    }
    ASSERT_GT(peak, 0);
    std::printf(
        "sweep at depth %.1f mm: peak %.4f N, largest 10 um jump %.2e N (%.2f%%), turn %.4f rad\n",
        depth * 1e3, peak, largest_jump, 100 * largest_jump / peak, largest_turn);
    EXPECT_LT(largest_jump, 0.01 * peak)
        << "depth " << depth << " jump " << largest_jump << " N of peak " << peak << " N";
    EXPECT_LT(largest_turn, 0.01) << "depth " << depth;  // rad per 10 um
  }
}

// The paper's breadth-first propagation alone (no relaxation) jumps where a node crosses the tool
// surface; the relaxed field does not (sphere_penetration.h, "Continuity").
TEST(SpherePenetration, RelaxationRemovesTheBorderJumps) {
  const auto t = block_scene(6, 6, 2, 0.004, kRadius);
  const auto sweep = [&](bool relax) {
    hvss::deformation::PenetrationOptions options;
    options.relax = relax;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    double jump = 0;
    for (double s = 0.006; s <= 0.018; s += 2e-6) {
      const Eigen::Vector3d c(s, 0.3 * s + 0.0041, 0.008 + kRadius - 0.0015);
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      for (const auto& p : sphere_penetration(frame_at(t, c), t.model.positions(), options).nodes) {
        f -= kStiffness * p.depth * p.direction;
      }
      if (previous.norm() > 0) jump = std::max(jump, (f - previous).norm());
      previous = f;
    }
    return jump;
  };
  const double paper = sweep(false), relaxed = sweep(true);
  std::printf("largest 2 um change of the node force: breadth-first %.3e N, relaxed %.3e N\n",
              paper, relaxed);
  EXPECT_GT(paper, 5 * relaxed);
}

TEST(PenaltyContact, NeedsPositionsWhenInContact) {
  const auto t = block_scene(4, 4, 2, 0.01, kRadius);
  auto frame = frame_at(t, {0.013, 0.013, 0.02 + kRadius - 0.001});
  ASSERT_TRUE(frame.in_contact());
  frame.positions = {};
  EXPECT_THROW(penalty_contact(frame, kStiffness), std::invalid_argument);
  frame.contacts.clear();
  EXPECT_TRUE(penalty_contact(frame, kStiffness).tool_force.isZero());
}

}  // namespace
