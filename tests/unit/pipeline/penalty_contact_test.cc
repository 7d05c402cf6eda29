// The penalty contact model: force along the contact normal, proportional to depth, and an
// exact reaction on the tissue nodes (action = reaction).

#include "server/deformation/penalty_contact.h"

#include <gtest/gtest.h>

namespace {

using hvss::collision::Contact;
using hvss::deformation::ContactFrame;
using hvss::deformation::penalty_contact;

hvss::scene::SurfaceTable table() { return {{"kidney", 0, {{0, 1, 2}, {1, 3, 2}}}}; }

TEST(PenaltyContact, NoContactNoForce) {
  const auto surfaces = table();
  ContactFrame frame{{0, 0, 0}, 0.005, std::nullopt, {}, &surfaces};
  const auto p = penalty_contact(frame, 300);
  EXPECT_TRUE(p.tool_force.isZero());
  EXPECT_TRUE(p.node_forces.empty());
}

TEST(PenaltyContact, ForceIsStiffnessTimesDepthAlongNormal) {
  const auto surfaces = table();
  Contact c{0, 0, {0.2, 0.3, 0.5}, {0, 0, 0}, {0, 0, 1}, 0.002};
  ContactFrame frame{{0, 0, 0.003}, 0.005, std::nullopt, {c}, &surfaces};
  const auto p = penalty_contact(frame, 300);
  EXPECT_TRUE(p.tool_force.isApprox(Eigen::Vector3d(0, 0, 0.6)));
}

TEST(PenaltyContact, ReactionSumsToMinusToolForce) {
  const auto surfaces = table();
  Contact a{0, 0, {0.2, 0.3, 0.5}, {0, 0, 0}, Eigen::Vector3d(0.1, 0, 1).normalized(), 0.002};
  Contact b{0, 1, {0.6, 0.1, 0.3}, {0, 0, 0}, Eigen::Vector3d(0, 0.2, 1).normalized(), 0.001};
  ContactFrame frame{{0, 0, 0.003}, 0.005, std::nullopt, {a, b}, &surfaces};
  const auto p = penalty_contact(frame, 250);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [node, f] : p.node_forces) {
    EXPECT_GE(node, 0);
    EXPECT_LE(node, 3);
    sum += f;
  }
  EXPECT_LT((sum + p.tool_force).norm(), 1e-12 * p.tool_force.norm());
  EXPECT_NEAR(p.tool_force.norm(), 250 * 0.002, 1e-12);  // deepest contact sets the depth
}

}  // namespace
