// Eq. 2 force variance, and what the map and smooth steps each do to it.
#include "common/haptics/force_variance.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "common/haptics/force_map.h"
#include "common/haptics/force_smoother.h"

namespace hvss::haptics {
namespace {

using Eigen::Vector3d;

TEST(ForceVariance, HandComputedExample) {
  // x: 0 1 3 2 -> diffs 1 2 -1 -> 1+4+1 = 6, /4 = 1.5
  // y: 5 5 5 5 -> 0;  z: 0 -2 0 2 -> 4+4+4 = 12, /4 = 3
  const std::vector<Vector3d> f = {Vector3d(0, 5, 0), Vector3d(1, 5, -2), Vector3d(3, 5, 0),
                                   Vector3d(2, 5, 2)};
  EXPECT_EQ(force_variance(f), Vector3d(1.5, 0.0, 3.0));
}

TEST(ForceVariance, FewerThanTwoSamplesAndConstantSignalGiveZero) {
  EXPECT_EQ(force_variance({}), Vector3d::Zero());
  const std::vector<Vector3d> one = {Vector3d(7, 8, 9)};
  EXPECT_EQ(force_variance(one), Vector3d::Zero());
  const std::vector<Vector3d> constant(1000, Vector3d(123.0, -4.0, 1e6));
  EXPECT_EQ(force_variance(constant), Vector3d::Zero());
  ForceVarianceAccumulator acc;
  EXPECT_EQ(acc.value(), Vector3d::Zero());
  for (const Vector3d& f : constant) acc.add(f);
  EXPECT_EQ(acc.value(), Vector3d::Zero());
}

TEST(ForceVariance, OnlineEqualsBatch) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 10.0);
  std::vector<Vector3d> f;
  ForceVarianceAccumulator acc;
  for (int i = 0; i < 5000; ++i) {
    f.emplace_back(n(rng), 100.0 + n(rng), n(rng) * n(rng));
    acc.add(f.back());
    if (i % 997 == 0 || i == 4999) {
      EXPECT_EQ(acc.value(), force_variance(f)) << i;  // same order of summation: bit for bit
      EXPECT_EQ(acc.count(), f.size());
    }
  }
  acc.reset();
  EXPECT_EQ(acc.count(), 0u);
  EXPECT_EQ(acc.value(), Vector3d::Zero());
}

TEST(ForceVariance, SmoothedStepIsStepAmountTimesLower) {
  // A step of height h over n samples: h^2/n raw; ramped over S ticks, S*(h/S)^2/n = h^2/(S n).
  constexpr int kN = 1000;
  constexpr double kH = 1.7;
  const int s = ForceSmoother::kDefaultStepAmount;
  std::vector<Vector3d> raw;
  std::vector<Vector3d> smoothed;
  ForceSmoother smoother(s);
  for (int t = 0; t < kN; ++t) {
    const Vector3d response = t >= 100 ? Vector3d(kH, 0.0, -kH) : Vector3d::Zero();
    raw.push_back(response);
    smoother.submit(response);
    smoothed.push_back(smoother.tick());
  }
  const Vector3d v_raw = force_variance(raw);
  const Vector3d v_smooth = force_variance(smoothed);
  EXPECT_NEAR(v_raw.x(), kH * kH / kN, 1e-15);
  EXPECT_NEAR(v_smooth.x(), kH * kH / (s * static_cast<double>(kN)), 1e-12);
  EXPECT_NEAR(v_raw.x() / v_smooth.x(), s, 1e-6 * s);
  EXPECT_NEAR(v_raw.z() / v_smooth.z(), s, 1e-6 * s);
  EXPECT_EQ(v_smooth.y(), 0.0);
}

TEST(ForceVariance, MapAloneAndMapPlusSmoothSeparately) {
  // docs/PAPER.md: Table III's "after smoothing" mixes the map's scale-down with the smoothing. A
  // noisy 500 Hz response of hundreds of N (held between arrivals), sampled at 1 kHz:
  // raw -> map (T = 2 N) -> smooth. Each step lowers Eq. 2 on its own.
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 30.0);
  const ForceMap map(ForceMapConfig{.force_threshold = 2.0, .common_force = 100.0});
  ForceSmoother smoother;
  ForceVarianceAccumulator raw, mapped, both;
  Vector3d response = Vector3d::Zero();
  for (int t = 0; t < 4000; ++t) {
    if (t % 2 == 0) {
      const double press = t < 500 ? 0.0 : 400.0;
      response = Vector3d(noise(rng), 0.3 * noise(rng), press + noise(rng));
    }
    const Vector3d m = map.apply(response);
    smoother.submit(m);
    raw.add(response);
    mapped.add(m);
    both.add(smoother.tick());
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(mapped.value()[a], raw.value()[a] / 1000) << a;  // scale-down ~(2/400)^2 and less
    EXPECT_LT(both.value()[a], mapped.value()[a] / 50) << a;   // smoothing on top of it
  }
  RecordProperty("raw_z", std::to_string(raw.value().z()));
  RecordProperty("map_z", std::to_string(mapped.value().z()));
  RecordProperty("map_smooth_z", std::to_string(both.value().z()));
}

}  // namespace
}  // namespace hvss::haptics
