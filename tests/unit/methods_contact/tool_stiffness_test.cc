// ForceMethod::tool_stiffness (for the client's local contact model): each method's reported
// S = -dF/dx against a central finite difference of its tool_force over a small tool
// displacement, with the tissue state frozen (the model is not stepped), on the code-made block.
#include "server/deformation/inserted_springs.h"
#include "server/response/deformable_model_force.h"
#include "server/response/insert_spring_force.h"
#include "server/response/penalty_force.h"
#include "tests/unit/methods_contact/block_fixture.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <iostream>

namespace hvss {
namespace {

constexpr double kRadius = 0.005;
constexpr double kStep = 1e-7;  // m: far below the mesh (2 mm) and the penetration (1 mm)

scene::TissueScene pressed_block() { return contact_testing::block_scene(6, 6, 3, 0.002, kRadius); }

// The tool 1 mm into the block's top (z = 6 mm), off the grid's symmetry lines so that nodes,
// edges and faces are all cut.
Eigen::Vector3d pressed_centre() { return {0.0061, 0.0058, 0.006 + kRadius - 0.001}; }

// -dF/dx by central differences; `method` is copied for each evaluation so its state (springs)
// is the one the reported stiffness was computed at.
template <class Method>
Eigen::Matrix3d finite_difference(const Method& method, const scene::TissueScene& t,
                                  const Eigen::Vector3d& c) {
  Eigen::Matrix3d s;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d d = kStep * Eigen::Vector3d::Unit(j);
    Method plus = method, minus = method;
    const Eigen::Vector3d fp = plus.tool_force(contact_testing::frame_at(t, c + d), t.model);
    const Eigen::Vector3d fm = minus.tool_force(contact_testing::frame_at(t, c - d), t.model);
    s.col(j) = -(fp - fm) / (2 * kStep);
  }
  return s;
}

TEST(ToolStiffness, PenaltyMatchesTheFiniteDifference) {
  const auto t = pressed_block();
  const Eigen::Vector3d c = pressed_centre();
  response::PenaltyForce penalty(300);
  const Eigen::Vector3d f = penalty.tool_force(contact_testing::frame_at(t, c), t.model);
  ASSERT_GT(f.z(), 0) << "the block pushes the tool up";
  const auto s = penalty.tool_stiffness();
  ASSERT_TRUE(s.has_value());
  // Pressing in raises the push: positive along the press.
  EXPECT_GT((*s)(2, 2), 0);
  const Eigen::Matrix3d fd = finite_difference(penalty, t, c);
  std::cout << "penalty S =\n" << *s << "\nfinite difference =\n" << fd << "\n";
  // The frame here is re-detected at each displaced centre (the server's next step would see
  // that), the method's own difference keeps this step's contacts: they agree while the contact
  // set is the same, to the differencing error.
  EXPECT_LE((*s - fd).norm(), 1e-3 * fd.norm());
}

TEST(ToolStiffness, InsertSpringIsKPerStickingSpringAndMatchesTheFiniteDifference) {
  const auto t = pressed_block();
  const Eigen::Vector3d c = pressed_centre();
  deformation::InsertSpringSettings settings;
  settings.anchor = deformation::SpringAnchor::balance;  // as with the contact surface
  response::InsertSpringForce springs(settings);
  springs.tool_force(contact_testing::frame_at(t, c), t.model);
  const int n = static_cast<int>(springs.springs().springs().size());
  ASSERT_GT(n, 0);
  const auto s = springs.tool_stiffness();
  ASSERT_TRUE(s.has_value());
  // Just inserted, every spring faces its balance point: none slips.
  EXPECT_TRUE(s->isApprox(settings.stiffness * n * Eigen::Matrix3d::Identity(), 1e-12));
  const Eigen::Matrix3d fd = finite_difference(springs, t, c);
  EXPECT_LE((*s - fd).norm(), 1e-6 * s->norm());
}

TEST(ToolStiffness, DeformableModelReportsNoneSoTheServerEstimates) {
  const auto t = pressed_block();
  response::DeformableModelForce dm;
  dm.tool_force(contact_testing::frame_at(t, pressed_centre()), t.model);
  EXPECT_FALSE(dm.tool_stiffness().has_value());
}

}  // namespace
}  // namespace hvss
