// The penalty contact model (Heidelberger et al. 2004 consistent depth): force from the
// penetration measured at the model's positions, and an exact reaction on the tissue nodes
// (action = reaction). The detailed tests are in tests/unit/methods_contact.

#include "server/deformation/penalty_contact.h"

#include <gtest/gtest.h>

#include <vector>

namespace {

using hvss::collision::Contact;
using hvss::deformation::ContactFrame;
using hvss::deformation::penalty_contact;

// Two triangles of a 10 mm square in z = 0, outward +z.
hvss::scene::SurfaceTable table() { return {{"kidney", 0, {{0, 1, 2}, {1, 3, 2}}}}; }
const std::vector<Eigen::Vector3d> kSquare = {
    {0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0.01, 0.01, 0}};
// The collision stage's contact only says which surface is touched; the depth is re-measured.
const Contact kTouch{0, 0, {1.0 / 3, 1.0 / 3, 1.0 / 3}, {0, 0, 0}, {0, 0, 1}, 0.001};

TEST(PenaltyContact, NoContactNoForce) {
  const auto surfaces = table();
  ContactFrame frame{{0, 0, 0}, 0.005, std::nullopt, {}, &surfaces};
  const auto p = penalty_contact(frame, 300);
  EXPECT_TRUE(p.tool_force.isZero());
  EXPECT_TRUE(p.node_forces.empty());
}

TEST(PenaltyContact, FaceContactIsStiffnessTimesDepthAlongNormal) {
  // 1 mm into the face interior, no vertex inside: one face contact.
  const auto surfaces = table();
  ContactFrame frame{{0.0025, 0.0025, 0.004}, 0.005, std::nullopt, {kTouch}, &surfaces};
  frame.positions = kSquare;
  const auto p = penalty_contact(frame, 300);
  EXPECT_TRUE(p.tool_force.isApprox(Eigen::Vector3d(0, 0, 0.3), 1e-9)) << p.tool_force.transpose();
}

TEST(PenaltyContact, ReactionSumsToMinusToolForce) {
  // Vertex 3 inside the sphere, faces around it overlapping.
  const auto surfaces = table();
  ContactFrame frame{{0.009, 0.0085, 0.003}, 0.005, std::nullopt, {kTouch}, &surfaces};
  frame.positions = kSquare;
  const auto p = penalty_contact(frame, 250);
  ASSERT_GT(p.tool_force.norm(), 0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [node, f] : p.node_forces) {
    EXPECT_GE(node, 0);
    EXPECT_LE(node, 3);
    sum += f;
  }
  EXPECT_LT((sum + p.tool_force).norm(), 1e-14 * p.tool_force.norm());
  EXPECT_GT(p.tool_force.z(), 0);  // pushes the tool out of the tissue
}

}  // namespace
