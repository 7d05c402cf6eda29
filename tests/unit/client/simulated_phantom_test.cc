#include "client/device/simulated_phantom.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using hvss::device::SimulatedPhantom;
using hvss::device::SimulatedPhantomConfig;

constexpr double kDt = 1e-3;

// A 30 mm circle in the x-y plane, one turn per 2 s (about 0.1 m/s), starting at its centre's
// right-hand point so the hand starts on the path.
Eigen::Vector3d circle(double t) {
  const double w = std::numbers::pi;
  return {0.030 * std::cos(w * t), 0.030 * std::sin(w * t), 0.0};
}

TEST(SimulatedPhantom, HandWithNoRenderedForceFollowsThePath) {
  SimulatedPhantomConfig config;
  config.initial_position = circle(0);
  SimulatedPhantom device(config, circle);
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    const auto s = device.read();
    if (k >= 500) worst = std::max(worst, (s.position - device.target_position()).norm());
    device.write(Eigen::Vector3d::Zero());
  }
  // Second-order tracking of a 0.3 m/s^2 centripetal acceleration with M = 0.345 kg and
  // k = 450 N/m: ~0.23 mm, plus Coulomb friction 0.04 N / 450 N/m ~ 0.09 mm.
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(worst, 1e-5);  // a real lag, not a kinematic copy of the path
  EXPECT_NEAR(device.time(), 4.0, 1e-9);
}

TEST(SimulatedPhantom, DefaultHandIsDampedAsDocumented) {
  SimulatedPhantom device({}, {});
  EXPECT_NEAR(device.moving_mass(), 0.345, 1e-12);
  EXPECT_NEAR(device.hand_damping(), 2 * 0.6 * std::sqrt(450 * 0.345), 1e-9);
}

TEST(SimulatedPhantom, ReadsSiUnitsQuantisedLikeTheEncoders) {
  SimulatedPhantomConfig config;
  config.initial_position = {0.01234567, -0.002, 0.0005};
  SimulatedPhantom device(config, {});
  const auto s = device.read();
  EXPECT_LE((s.position - config.initial_position).cwiseAbs().maxCoeff(), 0.0115e-3 + 1e-12);
  const double q = s.position.x() / 0.023e-3;
  EXPECT_NEAR(q, std::round(q), 1e-6);
}

TEST(SimulatedPhantom, WorkspaceIsAWall) {
  SimulatedPhantom device({}, [](double) { return Eigen::Vector3d(0.5, -0.5, 0.0); });
  for (int k = 0; k < 2000; ++k) {
    device.read();
    device.write(Eigen::Vector3d::Zero());
    ASSERT_LE(device.true_position().x(), 0.080 + 1e-12);
    ASSERT_GE(device.true_position().y(), -0.060 - 1e-12);
  }
  EXPECT_NEAR(device.true_position().x(), 0.080, 1e-12);
  EXPECT_NEAR(device.true_position().y(), -0.060, 1e-12);
  EXPECT_EQ(device.true_velocity().x(), 0.0);
}

TEST(SimulatedPhantom, PeakForceIsClampedAndNonFiniteIgnored) {
  SimulatedPhantom device({}, {});
  device.write(Eigen::Vector3d(0, 20, 0));
  EXPECT_NEAR(device.applied_force().norm(), 7.9, 1e-12);
  EXPECT_NEAR(device.applied_force().y(), 7.9, 1e-12);
  device.write(Eigen::Vector3d(NAN, 1, 0));
  EXPECT_EQ(device.applied_force().norm(), 0.0);
}

TEST(SimulatedPhantom, ThermalModelHoldsTheContinuousForceButPassesShortPeaks) {
  SimulatedPhantomConfig config;
  config.hand.attached = false;
  {
    SimulatedPhantom device(config, {});
    for (int k = 0; k < 50; ++k) device.write(Eigen::Vector3d(0, 7.0, 0));  // 50 ms peak
    EXPECT_NEAR(device.applied_force().y(), 7.0, 1e-12);
    EXPECT_FALSE(device.thermally_limited());
  }
  SimulatedPhantom device(config, {});
  for (int k = 0; k < 120'000; ++k) device.write(Eigen::Vector3d(0, 0, 3.0));  // 2 min at 3 N
  EXPECT_TRUE(device.thermally_limited());
  EXPECT_NEAR(device.force_rms(), 1.75, 0.02);
  EXPECT_NEAR(device.applied_force().norm(), 1.75, 0.05);
}

TEST(SimulatedPhantom, FreeMassAcceleratesAsFOverMAndFrictionStopsIt) {
  SimulatedPhantomConfig config;
  config.hand.attached = false;
  config.position_resolution = 0;
  SimulatedPhantom device(config, {});
  device.write(Eigen::Vector3d(0.5, 0, 0));
  // One step: dv = dt F / m, minus the Coulomb impulse dt Fc / m, less a little viscous loss.
  const double expected = kDt * (0.5 - 0.04) / 0.045;
  EXPECT_NEAR(device.true_velocity().x(), expected, 1e-3 * expected);
  // A force below the Coulomb friction does not move a resting tool.
  SimulatedPhantom resting(config, {});
  for (int k = 0; k < 100; ++k) resting.write(Eigen::Vector3d(0.03, 0, 0));
  EXPECT_EQ(resting.true_velocity().norm(), 0.0);
  // Coasting: friction stops the tool, it never reverses it.
  for (int k = 0; k < 2000; ++k) device.write(Eigen::Vector3d::Zero());
  EXPECT_EQ(device.true_velocity().norm(), 0.0);
  EXPECT_GT(device.true_position().x(), 0.0);
}

TEST(SimulatedPhantom, RejectsNonsense) {
  SimulatedPhantomConfig config;
  config.apparent_mass = 0;
  EXPECT_THROW(SimulatedPhantom(config, {}), std::invalid_argument);
}

}  // namespace
