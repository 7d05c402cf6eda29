// commonForce estimate for Eq. 1: mode of a decaying log-spaced histogram of |F| in contact.
#include "common/haptics/common_force_estimator.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <type_traits>

#include <gtest/gtest.h>

namespace hvss::haptics {
namespace {

constexpr double kDt = 1e-3;  // 1 kHz servo tick

static_assert(std::is_trivially_copyable_v<CommonForceEstimator>,
              "a plain value: no heap, copyable into the servo thread");

TEST(CommonForceEstimator, FallbackUntilEnoughContact) {
  CommonForceEstimator est(CommonForceEstimatorConfig{.min_contact_time = 0.1, .fallback = 3.0});
  EXPECT_EQ(est.common_force(), 3.0);
  for (int i = 0; i < 50; ++i) est.add(40.0, kDt);  // 50 ms of contact: not yet
  EXPECT_EQ(est.common_force(), 3.0);
  for (int i = 0; i < 100; ++i) est.add(40.0, kDt);
  EXPECT_NEAR(est.common_force(), 40.0, 40.0 * 0.15);
  est.reset();
  EXPECT_EQ(est.common_force(), 3.0);
  EXPECT_EQ(est.contact_time(), 0.0);
}

TEST(CommonForceEstimator, FindsTheModeOfANoisyContactForce) {
  // Log-normal |F| around 12 N with a long tail of rare large spikes: the mode, not the mean.
  CommonForceEstimator est;
  std::mt19937 rng(3);
  std::normal_distribution<double> log_noise(0.0, 0.15);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const double spike = u(rng) < 0.2 ? 1000.0 * u(rng) : 0.0;
    est.add(12.0 * std::exp(log_noise(rng)) + spike, kDt);
  }
  EXPECT_NEAR(est.common_force(), 12.0, 12.0 * 0.1);
}

TEST(CommonForceEstimator, IgnoresSamplesOutOfContactAndBadSamples) {
  CommonForceEstimator est;
  for (int i = 0; i < 1000; ++i) est.add(8.0, kDt);
  const double before = est.common_force();
  const double time = est.contact_time();
  for (int i = 0; i < 100000; ++i) est.add(0.0, kDt);  // 100 s without contact
  est.add(std::numeric_limits<double>::quiet_NaN(), kDt);
  est.add(8.0, 0.0);
  est.add(8.0, -1.0);
  est.add(8.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(est.common_force(), before);  // the estimate survives between touches
  EXPECT_EQ(est.contact_time(), time);
  EXPECT_NEAR(before, 8.0, 8.0 * 0.1);
}

TEST(CommonForceEstimator, ForgetsOldContactAfterAFewTimeConstants) {
  CommonForceEstimator est(CommonForceEstimatorConfig{.time_constant = 0.5});
  for (int i = 0; i < 5000; ++i) est.add(5.0, kDt);
  EXPECT_NEAR(est.common_force(), 5.0, 0.5);
  for (int i = 0; i < 250; ++i) est.add(200.0, kDt);  // 0.5 tau: the old mode still dominates
  EXPECT_NEAR(est.common_force(), 5.0, 0.5);
  for (int i = 0; i < 1500; ++i) est.add(200.0, kDt);  // 3.5 tau in total
  EXPECT_NEAR(est.common_force(), 200.0, 20.0);
  EXPECT_NEAR(est.contact_time(), 0.5, 1e-3);  // saturates at tau
}

TEST(CommonForceEstimator, ClampsToTheHistogramRangeAndAcceptsVectors) {
  CommonForceEstimator est(CommonForceEstimatorConfig{.min_force = 0.1, .max_force = 100.0});
  for (int i = 0; i < 500; ++i) est.add(std::numeric_limits<double>::infinity(), kDt);
  const double top = est.common_force();
  EXPECT_GT(top, 80.0);
  EXPECT_LE(top, 100.0 * (1 + 1e-12));
  est.reset();
  for (int i = 0; i < 500; ++i) est.add(Eigen::Vector3d(3.0, 0.0, -4.0), kDt);  // |F| = 5
  EXPECT_NEAR(est.common_force(), 5.0, 0.5);
}

// Two humps of about the same weight: blocks of 100 ms at 0.5 N and 110 ms at 0.8 N (two bins
// apart), so each new block tips the plain mode over to its own hump (docs/LATENCY.md: the mode
// of a press and a stroke). Returns how often the estimate moved by more than 20 % in one sample
// after the first second.
int hops_between_two_humps(CommonForceEstimator& est) {
  int hops = 0;
  double last = est.common_force();
  for (int block = 0; block < 40; ++block) {
    const bool low = block % 2 == 0;
    for (int i = 0; i < (low ? 100 : 110); ++i) {
      est.add(low ? 0.5 : 0.8, kDt);
      const double c = est.common_force();
      if (block >= 10 && std::abs(std::log(c / last)) > std::log(1.2)) ++hops;
      last = c;
    }
  }
  return hops;
}

TEST(CommonForceEstimator, PlainModeHopsBetweenTwoEqualHumps) {
  // Negative control for the hysteresis below: with h = 1 the estimate hops back and forth
  // (14 times in the 30 blocks counted).
  CommonForceEstimator est(CommonForceEstimatorConfig{.mode_hysteresis = 1.0});
  EXPECT_GE(hops_between_two_humps(est), 10);
}

TEST(CommonForceEstimator, HysteresisHoldsTheModeBetweenTwoEqualHumps) {
  CommonForceEstimator est(CommonForceEstimatorConfig{.mode_hysteresis = 1.5});
  EXPECT_EQ(hops_between_two_humps(est), 0);
  const double held = est.common_force();
  EXPECT_TRUE(std::abs(held - 0.5) < 0.1 || std::abs(held - 0.8) < 0.1) << held;
}

TEST(CommonForceEstimator, HysteresisStillConvergesToTheMode) {
  // The first samples (a rising press) make an early bin the held one; a stationary force that
  // outweighs it takes over, and after the distribution moves the estimate follows it.
  CommonForceEstimator est(CommonForceEstimatorConfig{.mode_hysteresis = 1.5});
  for (int i = 0; i < 300; ++i) est.add(0.2 + 0.002 * i, kDt);  // ramp 0.2 -> 0.8 N
  for (int i = 0; i < 2000; ++i) est.add(0.62, kDt);
  EXPECT_NEAR(est.common_force(), 0.62, 0.62 * 0.15);
  const int bin = est.mode_bin();
  for (int i = 0; i < 6000; ++i) est.add(3.0, kDt);  // 3 tau at a new force
  EXPECT_NEAR(est.common_force(), 3.0, 3.0 * 0.15);
  EXPECT_GT(est.mode_bin(), bin);
  est.reset();
  EXPECT_EQ(est.mode_bin(), -1);
}

TEST(CommonForceEstimator, RejectsBadConfiguration) {
  EXPECT_THROW(CommonForceEstimator(CommonForceEstimatorConfig{.min_force = 0.0}),
               std::invalid_argument);
  EXPECT_THROW(
      CommonForceEstimator(CommonForceEstimatorConfig{.min_force = 10.0, .max_force = 1.0}),
      std::invalid_argument);
  EXPECT_THROW(CommonForceEstimator(CommonForceEstimatorConfig{.time_constant = -1.0}),
               std::invalid_argument);
  EXPECT_THROW(CommonForceEstimator(CommonForceEstimatorConfig{.fallback = 0.0}),
               std::invalid_argument);
  EXPECT_THROW(CommonForceEstimator(CommonForceEstimatorConfig{.mode_hysteresis = 0.9}),
               std::invalid_argument);
  EXPECT_THROW(CommonForceEstimator(CommonForceEstimatorConfig{.mode_hysteresis = NAN}),
               std::invalid_argument);
}

}  // namespace
}  // namespace hvss::haptics
