#include "client/render/local_contact_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using hvss::render::AffineForceField;
using hvss::render::ContactModelBlender;
using hvss::render::evaluate;
using hvss::render::LocalContactModel;
using hvss::render::plane_model;

const Eigen::Vector3d kUp(0, 1, 0);

TEST(LocalContactModel, PlanePushesOutAndReleasesAbove) {
  const auto wall = plane_model({0, -0.02, 0}, {0, 2, 0}, 1500);  // normal normalised
  EXPECT_NEAR(wall.n().norm(), 1.0, 1e-15);
  const Eigen::Vector3d in = evaluate(wall, {0.01, -0.022, 0.005});
  EXPECT_NEAR(in.y(), 1500 * 0.002, 1e-12);  // 2 mm in: 3 N out along +n
  EXPECT_NEAR(in.x(), 0, 1e-15);
  EXPECT_EQ(evaluate(wall, {0, -0.019, 0}), Eigen::Vector3d::Zero());  // above: released
  EXPECT_EQ(evaluate(wall, {0, -0.02, 0}), Eigen::Vector3d::Zero());   // on the surface
}

TEST(LocalContactModel, GeneralLinearisationAroundTheReference) {
  LocalContactModel m;
  m.valid = true;
  m.normal = {0, 1, 0};
  m.reference_position = {0.001, 0.002, 0.003};
  m.reference_force = {0.1, 2.0, 0.0};
  m.stiffness = {-100, 0, 0, 0, -800, 50, 0, 0, -100};
  const Eigen::Vector3d x(0.002, 0.001, 0.003);
  const Eigen::Vector3d expected = m.f_ref() + m.K() * (x - m.x_ref());  // (0.1 - 0.1, 2 + 0.8, 0)
  EXPECT_TRUE(evaluate(m, x).isApprox(expected, 1e-12));
  EXPECT_NEAR(m.K()(1, 2), 50, 0);  // row-major
  // Pulled out far enough that the linearised force points into the tissue: released, all of it.
  EXPECT_EQ(evaluate(m, {0.0, 0.0055, 0.003}), Eigen::Vector3d::Zero());
}

TEST(LocalContactModel, InvalidOrNonFiniteModelsGiveNoForce) {
  auto m = plane_model({0, 0, 0}, kUp, 1000);
  m.valid = false;
  EXPECT_EQ(evaluate(m, {0, -0.01, 0}), Eigen::Vector3d::Zero());
  m = plane_model({0, 0, 0}, kUp, 1000);
  m.stiffness[4] = NAN;
  EXPECT_FALSE(hvss::render::is_finite(m));
  EXPECT_EQ(evaluate(m, {0, -0.01, 0}), Eigen::Vector3d::Zero());
}

TEST(ContactModelBlender, FadesInLinearlyOverNTicks) {
  ContactModelBlender blender(10);
  const Eigen::Vector3d x(0, -0.004, 0);
  blender.set_target(plane_model({0, 0, 0}, kUp, 1000));  // 4 N at x
  for (int k = 1; k <= 10; ++k) {
    blender.tick();
    EXPECT_NEAR(blender.evaluate(x).y(), 0.4 * k, 1e-12) << k;
  }
  blender.tick();
  EXPECT_EQ(blender.evaluate(x).y(), 4.0);  // settled exactly
  EXPECT_EQ(blender.weight(), 1.0);
}

TEST(ContactModelBlender, RestartMidFadeIsContinuousAndStiffnessIsNotLagged) {
  ContactModelBlender blender(16);
  const Eigen::Vector3d x(0, -0.003, 0);
  blender.set_target(plane_model({0, 0, 0}, kUp, 1000));
  for (int k = 0; k < 5; ++k) blender.tick();
  const Eigen::Vector3d before = blender.evaluate(x);
  // The surface moved 1 mm down (the tissue deformed): a jump of 1 N at x.
  blender.set_target(plane_model({0, -0.001, 0}, kUp, 1000));
  EXPECT_TRUE(blender.evaluate(x).isApprox(before, 1e-15));  // no jump at the restart
  Eigen::Vector3d previous = before;
  for (int k = 0; k < 16; ++k) {
    blender.tick();
    const Eigen::Vector3d now = blender.evaluate(x);
    EXPECT_LE((now - previous).norm(), (2.0 - before.y()) / 16 + 1e-12) << k;
    previous = now;
  }
  EXPECT_NEAR(previous.y(), 2.0, 1e-12);
  // Settled: moving the tool changes the force at once with the full stiffness.
  EXPECT_NEAR(blender.evaluate({0, -0.004, 0}).y() - previous.y(), 1.0, 1e-12);
}

TEST(ContactModelBlender, InvalidModelFadesOutAndResetDropsAtOnce) {
  ContactModelBlender blender(4);
  const Eigen::Vector3d x(0, -0.002, 0);
  blender.set_target(plane_model({0, 0, 0}, kUp, 1000));
  for (int k = 0; k < 4; ++k) blender.tick();
  blender.set_target(LocalContactModel{});
  blender.tick();
  EXPECT_NEAR(blender.evaluate(x).y(), 1.5, 1e-12);
  blender.reset();
  EXPECT_EQ(blender.evaluate(x), Eigen::Vector3d::Zero());
  EXPECT_THROW(ContactModelBlender(0), std::invalid_argument);
}

TEST(AffineForceField, BlendOfOppositeNormalsUsesTheNewerOne) {
  auto a = AffineForceField::from(plane_model({0, 0, 0}, kUp, 1000));
  auto b = AffineForceField::from(plane_model({0, 0, 0}, -kUp, 1000));
  EXPECT_EQ(AffineForceField::blend(a, b, 0.5).normal, b.normal);
}

}  // namespace
