#include "client/render/local_contact_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace {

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
  blender.set_target(plane_model({0, 0, 0}, kUp, 1000));  // 3 N at x
  for (int k = 0; k < 5; ++k) blender.tick();
  const Eigen::Vector3d before = blender.evaluate(x);
  EXPECT_NEAR(before.y(), 3.0 * 5 / 16, 1e-12);
  // The surface moved 1 mm down (the tissue deformed): 2 N at x, a jump of 1 N.
  blender.set_target(plane_model({0, -0.001, 0}, kUp, 1000));
  EXPECT_TRUE(blender.evaluate(x).isApprox(before, 1e-15));  // no jump at the restart
  // Each model's increment ramps in at 1/16 of itself per tick: |0 -> 3| and |3 -> 2|.
  Eigen::Vector3d previous = before;
  for (int k = 0; k < 16; ++k) {
    blender.tick();
    const Eigen::Vector3d now = blender.evaluate(x);
    EXPECT_LE((now - previous).norm(), (3.0 + 1.0) / 16 + 1e-12) << k;
    previous = now;
  }
  // 16 ticks after the second model arrived it is all there is, exactly.
  EXPECT_EQ(previous.y(), 2.0);
  EXPECT_EQ(blender.models(), 1u);
  // Settled: moving the tool changes the force at once with the full stiffness.
  EXPECT_NEAR(blender.evaluate({0, -0.004, 0}).y() - previous.y(), 1.0, 1e-12);
}

// The 200-ms failure of docs/LATENCY.md: a model that arrives far out of date, evaluated where
// the tool is now, is far outside its range. Its linearisation there is a large pulling force;
// blended as an affine field it dragged the blend past its release (a dropout to zero). Blending
// the clamped forces, it fades in as the zero it says: the contact in hand is faded out
// linearly, never cut, and never pulls.
TEST(ContactModelBlender, AModelFarOutsideItsRangeFadesInAsZeroNotAsAPull) {
  ContactModelBlender blender(16);
  const Eigen::Vector3d x(0, -0.002, 0);
  blender.set_target(plane_model({0, 0, 0}, kUp, 1000));  // 2 N at x
  for (int k = 0; k < 16; ++k) blender.tick();
  // Surface 10 mm below x: the linearisation at x is -8 N (a pull of four times the force in
  // hand); clamped, it is 0.
  const auto stale = plane_model({0, -0.012, 0}, kUp, 1000);
  EXPECT_EQ(evaluate(stale, x), Eigen::Vector3d::Zero());
  blender.set_target(stale);
  for (int k = 1; k <= 16; ++k) {
    blender.tick();
    const Eigen::Vector3d f = blender.evaluate(x);
    EXPECT_NEAR(f.y(), 2.0 * (16 - k) / 16, 1e-12) << k;  // a linear fade, not a cut at k = 4
    EXPECT_GE(f.y(), 0.0);
  }
}

// Random streams of models (bursts of several in one tick, gaps, invalid ones): the blend is a
// convex combination of the models' clamped forces, so it is bounded by them and never pulls;
// a new model never changes the force in the tick it arrives; the force changes per tick by at
// most the weights' change, 2 (models - 1) / fade_ticks, times the largest force; and the
// blender never holds more than fade_ticks + 1 models (the room reserved in its constructor).
TEST(ContactModelBlender, RandomModelStreamsAreContinuousBoundedAndFitTheReservedRoom) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (const int fade : {1, 4, 16}) {
    ContactModelBlender blender(fade);
    const Eigen::Vector3d x(0, -0.002, 0);
    double largest = 0;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (int t = 0; t < 3000; ++t) {
      const int arrivals = u(rng) < 0.3 ? 1 + static_cast<int>(3 * u(rng)) : 0;
      for (int a = 0; a < arrivals; ++a) {
        LocalContactModel m =
            plane_model({0, 0.004 * (u(rng) - 0.7), 0},
                        Eigen::Vector3d(u(rng) - 0.5, 1, u(rng) - 0.5), 500 + 1500 * u(rng));
        if (u(rng) < 0.1) m.valid = false;
        largest = std::max(largest, evaluate(m, x).norm());
        const Eigen::Vector3d at_arrival = blender.evaluate(x);
        blender.set_target(m);
        EXPECT_EQ(blender.evaluate(x), at_arrival) << "fade " << fade << " tick " << t;
      }
      const auto held = static_cast<double>(blender.models());
      blender.tick();
      const Eigen::Vector3d f = blender.evaluate(x);
      EXPECT_LE(f.norm(), largest + 1e-12);
      EXPECT_GE(f.y(), -1e-12);  // every model's normal points up: no pull
      EXPECT_LE((f - previous).norm(), largest * 2 * std::max(0.0, held - 1) / fade + 1e-12)
          << "fade " << fade << " tick " << t;
      EXPECT_LE(blender.models(), static_cast<std::size_t>(fade) + 1);
      previous = f;
    }
  }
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

}  // namespace
