// client/render/stiffness_limit.h: the rendered stiffness (map slope x model stiffness) is kept
// within the device's rated stiffness; and the servo loop's map gain never jumps.
#include "client/render/stiffness_limit.h"
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using hvss::render::evaluate;
using hvss::render::limit_stiffness;
using hvss::render::plane_model;
using hvss::render::stiffness_fraction;

const Eigen::Vector3d kDevice{1860.0, 2350.0, 1480.0};  // PHANToM Desktop, N/m

TEST(StiffnessLimit, FractionIsTheLargestWhitenedEigenvalue) {
  const auto z = plane_model({0, 0, 0.02}, {0, 0, 1}, 740.0);
  EXPECT_NEAR(stiffness_fraction(z, kDevice), 0.5, 1e-12);
  const auto y = plane_model({0, 0.02, 0}, {0, 1, 0}, 2350.0);
  EXPECT_NEAR(stiffness_fraction(y, kDevice), 1.0, 1e-12);
  EXPECT_EQ(stiffness_fraction(hvss::render::LocalContactModel{}, kDevice), 0.0);  // invalid
}

TEST(StiffnessLimit, ScalesTheSlopeAndKeepsTheForceAtTheReference) {
  auto m = plane_model({0, 0, 0.02}, {0, 0, 1}, 1480.0);
  m.reference_position = {0, 0, 0.019};  // 1 mm in
  m.reference_force = {0, 0, 1.48};
  const auto limited = limit_stiffness(m, 4.0, kDevice);  // the map's slope at zero is 4
  EXPECT_NEAR(4.0 * stiffness_fraction(limited, kDevice), 1.0, 1e-12);
  EXPECT_EQ(limited.reference_force, m.reference_force);
  EXPECT_EQ(limited.reference_position, m.reference_position);
  EXPECT_EQ(limited.normal, m.normal);
  const Eigen::Vector3d x_ref = m.x_ref();
  EXPECT_TRUE(evaluate(limited, x_ref).isApprox(evaluate(m, x_ref), 1e-12));
  // 1 mm deeper: a quarter of the model's 1.48 N more.
  const Eigen::Vector3d deeper = x_ref - Eigen::Vector3d(0, 0, 1e-3);
  EXPECT_NEAR(evaluate(limited, deeper).z(), 1.48 + 0.37, 1e-9);
}

TEST(StiffnessLimit, LeavesWhatIsWithinTheLimitAndBadGainsAlone) {
  const auto m = plane_model({0, 0, 0.02}, {0, 0, 1}, 700.0);
  EXPECT_EQ(limit_stiffness(m, 2.0, kDevice).stiffness, m.stiffness);  // 2 x 700 < 1480
  EXPECT_EQ(limit_stiffness(m, 0.3, kDevice).stiffness, m.stiffness);
  const auto stiff = plane_model({0, 0, 0.02}, {0, 0, 1}, 1480.0);
  for (const double g : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_EQ(limit_stiffness(stiff, g, kDevice).stiffness, stiff.stiffness) << g;
}

// A constant 50 mN contact force (a model with no stiffness) held for 0.6 s: the commonForce
// estimate jumps from its 1 N fallback to ~50 mN once it has 0.1 s of contact, a 20x gain of
// the map. Followed at once, the device force steps by most of its final value in one tick;
// followed through the lag, no tick changes it by more than a few per cent of it.
double largest_step_over_final(double follow_s) {
  hvss::device::SimulatedPhantomConfig dc;
  dc.initial_position = {0, 0, 0.01};
  hvss::device::SimulatedPhantom sim(dc, {});
  hvss::servo::ServoConfig config;
  config.common_force_follow_s = follow_s;
  hvss::servo::ServoLoop loop(sim, config);
  hvss::servo::Feedback fb;
  fb.seq = 1;
  fb.model.valid = true;
  fb.model.normal = {0, 0, 1};
  fb.model.reference_force = {0, 0, 0.05};
  loop.feedback_input().publish(fb);
  double previous = 0, largest = 0, final = 0;
  for (int k = 0; k < 600; ++k) {
    const auto& row = loop.tick(std::int64_t{k} * 1'000'000);
    final = std::hypot(row.device[0], row.device[1], row.device[2]);
    if (k > 20) largest = std::max(largest, std::abs(final - previous));  // after the fade-in
    previous = final;
  }
  return largest / final;
}

TEST(ServoMapGain, FollowsTheCommonForceEstimateWithoutAJump) {
  EXPECT_GT(largest_step_over_final(0.0), 0.5);  // the jump the follower removes
  EXPECT_LT(largest_step_over_final(0.05), 0.05);
}

TEST(ServoMapGain, RejectsABadFollowTime) {
  hvss::device::SimulatedPhantom sim(hvss::device::SimulatedPhantomConfig{}, {});
  hvss::servo::ServoConfig config;
  config.common_force_follow_s = -1;
  EXPECT_THROW(hvss::servo::ServoLoop(sim, config), std::invalid_argument);
}

}  // namespace
